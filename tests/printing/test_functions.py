"""Every printer spells the functions the models need (ACOS, ATAN2) the way its
language does, with ATAN2's arguments in the order y, x."""

from __future__ import annotations

import math

import pytest

from formac import parse
from formac.printing import c as c_printer
from formac.printing import fortran, latex, numpy_code, pli, twod
from formac.printing.linear import linear

# (printer, ATAN2(Y, 2*X), ACOS(A/B)), written from each language's manual:
# FORTRAN 77 ATAN2/DATAN2 and ACOS/DACOS; PL/I ATAN(y, x) (two arguments) and
# ACOS; C99 atan2 and acos; numpy arctan2 and arccos; LaTeX has no atan2 of its
# own, so amsmath's \operatorname names it (and \arccos is standard).
SPELLINGS = [
    ("linear", linear, "ATAN2(Y,2*X)", "ACOS(A/B)"),
    ("f77", fortran.expression, "ATAN2(Y,2*X)", "ACOS(A/B)"),
    ("f77d", lambda t: fortran.expression(t, double=True), "DATAN2(Y,2*X)", "DACOS(A/B)"),
    ("pli", pli.expression, "ATAN(Y,2*X)", "ACOS(A/B)"),
    ("c", c_printer.expression, "atan2(Y, 2*X)", "acos(A/B)"),
    ("numpy", numpy_code.expression, "np.arctan2(Y, 2*X)", "np.arccos(A/B)"),
    ("latex", latex.latex, r"\operatorname{atan2}\left(Y, 2\,X\right)",
     r"\arccos\left(\frac{A}{B}\right)"),
]


@pytest.mark.parametrize(("printer", "atan2", "acos"), [s[1:] for s in SPELLINGS],
                         ids=[s[0] for s in SPELLINGS])
def test_atan2_and_acos_spellings(printer, atan2, acos):
    assert printer(parse("ATAN2(Y, 2*X)")) == atan2
    assert printer(parse("ACOS(A/B)")) == acos


def test_numbers_as_arguments_are_reals_where_the_language_needs_them():
    assert fortran.expression(parse("ATAN2(1, -X)"), double=True) == "DATAN2(1.D0,-X)"
    assert pli.expression(parse("ATAN2(1, -X)")) == "ATAN(1.0000000E+00,-X)"


def test_two_d_output():
    assert twod.render("Z", parse("ATAN2(Y, X)")) == ["Z = ATAN2(Y,X)"]
    assert twod.render("Z", parse("ACOS(C)")) == ["Z = ACOS(C)"]


@pytest.mark.parametrize(("y", "x"), [(1.0, 2.0), (1.0, -2.0), (-1.0, -2.0), (-1.0, 2.0)])
def test_numpy_atan2_covers_every_quadrant(y, x):
    import numpy as np

    text = numpy_code.expression(parse("ATAN2(Y, X) + ACOS(C)"))
    got = eval(text, {"np": np, "X": x, "Y": y, "C": 0.25})
    assert got == pytest.approx(math.atan2(y, x) + math.acos(0.25), rel=1e-15)

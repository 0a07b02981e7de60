"""Kernel bugs first met through scripts (now fixed), kept as regression tests."""

from __future__ import annotations

import io
import math
import re

import pytest

import formac
from formac.errors import FormacError, FormacEvalError
from formac.lang.interp import run_script
from tests.conftest import assert_same_for_every_hash_seed


def test_float_overflow_is_a_formac_error():
    with pytest.raises(FormacError):
        run_script("LET(A = 2.0**10000);", "s", out=io.StringIO())
    with pytest.raises(FormacError):
        run_script("LET(A = EXP(1.0)**1000.0);", "s", out=io.StringIO())


def test_huge_exact_power_is_an_error_not_a_hang():
    with pytest.raises(FormacError, match="bits"):
        run_script("LET(A = 9**9**9);", "s", out=io.StringIO())


@pytest.mark.parametrize(("text", "message"), [
    ("1E308*10.0", "inf is not a finite number"),
    ("-1E308*10.0", "-inf is not a finite number"),
    ("1E309", "inf is not a finite number"),
    ("1E308+1E308", "inf is not a finite number"),
    ("A+1E308*10", "inf is not a finite number"),
    ("10.0**400", "overflows a float"),
    ("(1E-200)**(-2)", "overflows a float"),
    ("EXP(1000.0)", "range error"),
])
def test_float_infinity_does_not_escape(text, message):
    with pytest.raises(FormacEvalError, match=re.escape(message)):
        formac.parse(text)
    with pytest.raises(FormacEvalError, match=re.escape(message)):
        run_script(f"LET(A = {text});", "s", out=io.StringIO())


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_a_number_that_is_not_finite_is_refused(value):
    with pytest.raises(FormacEvalError, match="is not a finite number"):
        formac.num(value)


def test_the_largest_floats_print_and_read_back():
    for text in ("1.7976931348623157E308*A", "-1E308*A+5E-324*B", "2.0**1023"):
        t = formac.parse(text)
        assert all(math.isfinite(n.args[0]) for n in formac.postorder(t) if n.head == "NUM")
        assert formac.parse(formac.linear(t)) is t


def test_term_digests_are_the_same_in_every_process():
    # was a kernel bug (hash(None) in make()), kept as a guard
    assert_same_for_every_hash_seed("import formac; print(formac.parse('A+B').digest)", range(3))


def test_product_of_equal_powers_is_canonical():
    x = formac.parse("A**N")
    assert x * x is x**2
    z = formac.parse("(A*B)**(1/2)")
    assert formac.parse(formac.linear(z * z)) is z * z

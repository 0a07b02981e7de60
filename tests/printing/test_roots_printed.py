"""Fractional powers in the C and FORTRAN printers: the power 1/2 is the
square-root call, every other fraction a real power (C's pow, FORTRAN's **
of a real quotient), and a negative exponent a quotient.  Written by hand
from each language's spelling."""

from __future__ import annotations

import pytest

from formac import parse
from formac.printing import c, fortran


@pytest.mark.parametrize(("text", "in_c", "in_fortran"), [
    ("X**(1/2)", "sqrt(X)", "SQRT(X)"),
    ("(A+B)**(1/2)", "sqrt(A+B)", "SQRT(A+B)"),
    ("X**(-1/2)", "1.0/sqrt(X)", "1./SQRT(X)"),
    ("X**(1/3)", "pow(X, 1.0/3.0)", "X**(1./3.)"),
    ("X**(3/2)", "pow(X, 3.0/2.0)", "X**(3./2.)"),
])
def test_fractional_powers(text, in_c, in_fortran):
    assert c.expression(parse(text)) == in_c
    assert fortran.expression(parse(text)) == in_fortran

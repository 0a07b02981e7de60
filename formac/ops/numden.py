"""NUM and DEN: numerator and denominator.

For a product, the denominator collects the factors with negative exponents
and the denominator of the numeric coefficient.  For a sum, the terms are put
over one common denominator (each distinct denominator factor at its highest
power, and the least common multiple of the coefficient denominators), and
the numerator is the sum of each term times that denominator (simplified, not
expanded).  ``NUM(e)/DEN(e)`` always equals ``e``.
"""

from __future__ import annotations

from fractions import Fraction
from math import lcm

from formac.core import canon
from formac.core.term import ADD, MUL, NUM, Term

__all__ = ["denominator", "numerator"]


def _den_parts(t: Term) -> tuple[int, dict]:
    """(integer denominator, {base: positive exponent}) of one term."""
    h = t.head
    if h is NUM:
        v = t.args[0]
        return (v.denominator if type(v) is Fraction else 1), {}
    if h is MUL:
        c = t.args[0]
        d = c.denominator if type(c) is Fraction else 1
        return d, {b: -e for b, e in t.args[1] if e < 0}
    return 1, {}


def _common(t: Term) -> tuple[int, dict]:
    if t.head is not ADD:
        return _den_parts(t)
    const = t.args[0]
    d = const.denominator if type(const) is Fraction else 1
    fac: dict = {}
    for x, c in t.args[1]:
        dc = c.denominator if type(c) is Fraction else 1
        dx, fx = _den_parts(x)
        d = lcm(d, dc * dx)
        for b, e in fx.items():
            if e > fac.get(b, 0):
                fac[b] = e
    return d, fac


def denominator(t: Term) -> Term:
    """DEN(t)."""
    d, fac = _common(t)
    return canon.mul_seq([canon.num(d)] + [canon.power(b, canon.num(e)) for b, e in fac.items()])


def numerator(t: Term) -> Term:
    """NUM(t)."""
    den = denominator(t)
    if t.head is ADD:
        parts = [canon.mul(canon.num(t.args[0]), den)]
        parts += [canon.mul_seq([canon.num(c), x, den]) for x, c in t.args[1]]
        return canon.add_seq(parts)
    return canon.mul(t, den)

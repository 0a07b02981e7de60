"""The sparse polynomials behind EXPAND, checked against naive dict arithmetic.

The reference here multiplies monomials by adding exponents in a dict and
polynomials term by term; it shares no code with ``formac.ops.poly``.
"""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from formac import expand, parse
from formac.core import term as term_module
from formac.core.canon import add_seq, mul_seq, num, power, sym
from formac.core.term import sweep
from formac.ops.poly import poly_mul, poly_pow


def ref_mono_mul(a: tuple, b: tuple) -> tuple:
    d: dict = {}
    for k, e in (*a, *b):
        d[k] = d.get(k, 0) + e
    return tuple(sorted((k, e) for k, e in d.items() if e != 0))


def ref_mul(p: dict, q: dict) -> dict:
    out: dict = {}
    for m1, c1 in p.items():
        for m2, c2 in q.items():
            m = ref_mono_mul(m1, m2)
            out[m] = out.get(m, 0) + c1 * c2
    return {m: c for m, c in out.items() if c != 0}


def ref_pow(p: dict, n: int) -> dict:
    out = {(): 1}
    for _ in range(n):
        out = ref_mul(out, p)
    return out


coefficients = st.one_of(st.integers(-5, 5).filter(bool),
                         st.fractions(-3, 3, max_denominator=4).filter(bool))
monomials = st.lists(st.tuples(st.integers(0, 4), st.integers(-2, 3).filter(bool)),
                     max_size=3).map(lambda xs: tuple(sorted(dict(xs).items())))
polys = st.dictionaries(monomials, coefficients, max_size=4)


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(st.lists(coefficients, min_size=2, max_size=5), st.integers(0, 7))
def test_power_of_distinct_kernels_is_the_repeated_product_in_sorted_order(cs, n):
    # (c0*k0 + c1*k1 + ...)**n: the multinomial walk, against n multiplications
    p = {((i, 1),): c for i, c in enumerate(cs)}
    got = poly_pow(p, n)
    assert got == ref_pow(p, n)
    if n >= 2:  # the walk promises sorted monomials (to_term relies on it)
        assert list(got) == sorted(got)


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(polys, st.integers(0, 4))
def test_power_of_any_polynomial(p, n):
    assert poly_pow(p, n) == ref_pow(p, n)


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(polys, polys)
def test_product(p, q):
    assert poly_mul(p, q) == ref_mul(p, q)


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(monomials, coefficients, polys)
def test_monomial_times_polynomial(m, c, q):
    assert poly_mul({m: c}, q) == ref_mul({m: c}, q)


@settings(max_examples=100, deadline=None)
@given(st.lists(coefficients, min_size=2, max_size=4), st.integers(2, 6))
def test_expanded_power_of_a_sum_is_canonical(cs, n):
    # the sum is built from the sorted walk without a sort: it must still be
    # the canonical term (the one-line form reads back as the same object),
    # and equal to the expansion of the power written as a product
    names = [sym(x) for x in "ABCD"[:len(cs)]]
    s = add_seq([mul_seq([num(c), k]) for c, k in zip(cs, names, strict=True)])
    r = expand(power(s, num(n)))
    assert parse(str(r)) is r
    # the same sum built by the canonicalising constructors from the reference
    ref = ref_pow({((i, 1),): c for i, c in enumerate(cs)}, n)
    built = add_seq([mul_seq([num(c)] + [power(names[i], num(e)) for i, e in m])
                     for m, c in ref.items()])
    assert r is built


def test_hand_worked_square():
    # (A + 2*B)**2 = A**2 + 4*A*B + 4*B**2
    r = expand(parse("(A+2*B)**2"))
    assert r is parse("A**2+4*A*B+4*B**2")
    assert expand(parse("(A/2-B)**3")) is parse("A**3/8-3*A**2*B/4+3*A*B**2/2-B**3")


def test_fraction_coefficients_are_normalised():
    # (A/2 + B/2)**2 = A**2/4 + A*B/2 + B**2/4: no Fraction with denominator 1 left
    p = poly_pow({((0, 1),): Fraction(1, 2), ((1, 1),): Fraction(1, 2)}, 2)
    assert p == {((0, 2),): Fraction(1, 4), ((0, 1), (1, 1)): Fraction(1, 2),
                 ((1, 2),): Fraction(1, 4)}
    q = poly_pow({((0, 1),): Fraction(2, 1), ((1, 1),): 1}, 2)
    assert all(type(c) is int for c in q.values())


@pytest.mark.parametrize("text", ["(A+B+C+D)*(E+F)*SIN(X*(Y+1))", "SIN(X*(Y+Z))*(G+H+I+J)**2",
                                  "COS(X+Y)+(A+B+C+D)*(E+F)"])
def test_a_sweep_during_an_expansion_that_reuses_remembered_polynomials(text):
    # EXPAND does not walk into a subterm whose polynomial it remembers; a sweep
    # that empties that memory half-way (here forced at the first new term) must
    # not leave it without the subterm's polynomial (was a KeyError)
    e = parse(text)
    sweep()
    expand(parse("(A+B+C+D)*(E+F)+(G+H+I+J)**2"))  # remembers both sums' products
    try:
        term_module._sweep_at = 0
        got = expand(e)
    finally:
        term_module._sweep_at = term_module.SWEEP_MIN
    sweep()
    assert got is expand(e)


# ---- EXPAND where kernel powers interact: fractional, symbolic and numeric ----------

def _same_value(a, b, point: dict) -> None:
    # float values at a point where every base under a fractional power is positive
    from formac import evaluate

    assert evaluate(a, point, exact=False) == pytest.approx(
        evaluate(b, point, exact=False), rel=1e-12)


POINT = {"X": Fraction(3, 7), "Y": Fraction(5, 3), "Z": Fraction(2, 9), "A": Fraction(1, 3),
         "B": Fraction(4, 5), "C": Fraction(7, 2), "D": Fraction(1, 6)}


@pytest.mark.parametrize(("text", "want"), [
    # (X+Y)**(1/2)*(1+(X+Y)**(1/2)) = (X+Y)**(1/2) + (X+Y): the second term is a
    # sum again, multiplied out by X
    ("X*(X+Y)**(1/2)*(1+(X+Y)**(1/2))", "X**2+X*Y+X*(X+Y)**(1/2)"),
    # (1+s)**2 = 1 + 2s + s**2 with s**2 = A+B
    ("(1+(A+B)**(1/2))**2", "1+A+B+2*(A+B)**(1/2)"),
    # (s+1)**3 * s with s**3 = X+Y: s**4 + 3s**3 + 3s**2 + s, s**4 = (X+Y)*s
    ("((X+Y)**(1/3)+1)**3*(X+Y)**(1/3)",
     "X*(X+Y)**(1/3)+Y*(X+Y)**(1/3)+3*X+3*Y+3*(X+Y)**(2/3)+(X+Y)**(1/3)"),
    # (s+Z)*(s-Z) with s = 2**(1/2): s**2 - Z**2 = 2 - Z**2
    ("(2**(1/2)+Z)*(2**(1/2)-Z)", "2-Z**2"),
    # (1+s)**3 = 1 + 3s + 3s**2 + s**3 = 1 + 3s + 6 + 2s
    ("(1+2**(1/2))**3", "7+5*2**(1/2)"),
    # (p+1)**2 with p = X**A: p**2 is X**(2*A), not (X**A)**2
    ("(X**A+1)**2", "X**(2*A)+2*X**A+1"),
    # (X**A+X)**2 = X**(2*A) + 2*X*X**A + X**2, and X*X**A is X**(A+1)
    ("(X**A+X)**2", "X**(2*A)+2*X**(A+1)+X**2"),
    # a non-integer power of what expands to one monomial stays whole, as power()
    # keeps it: the square root of X**2 is |X|, not X
    ("(X**2*(Y+1)-X**2*Y)**(1/2)", "(X**2)**(1/2)"),
    ("(X*(Y+1)-X*Y)**(1/2)", "X**(1/2)"),  # (a kernel: X**(1/2) itself)
    # the sum kept as a kernel under a negative power is primitive: 2*A+2*D is 2*(A+D)
    ("(2*A+(B+C)**2-B**2-2*B*C-C**2+2*D)**(-1)", "(A+D)**(-1)/2"),
    # the whole part of a power of a sum is multiplied out: (A+B)*(A+B)**(1/2)
    ("(A+B)**(1/2)*(A+B)", "A*(A+B)**(1/2)+B*(A+B)**(1/2)"),
    ("(A+B)**(3/2)*(A+B)**(1/2)", "A**2+2*A*B+B**2"),
    ("(A+B)**(-3/2)", "(A+B)**(-3/2)"),  # (not a negative one: numerator-level expansion)
])
def test_expand_settles_interacting_powers(text, want):
    from formac.core import check_tree
    from formac.core.check import check_expanded

    e = parse(text)
    r = expand(e)
    assert r is parse(want)
    check_expanded(check_tree(r))
    assert expand(r) is r
    _same_value(r, e, POINT)


def test_a_factor_that_expands_to_zero_under_a_negative_power_is_a_division_by_zero():
    from formac import FormacZeroDivisionError

    with pytest.raises(FormacZeroDivisionError):
        expand(parse("(A*(B+1)-A*B-A)**(-1)"))


def test_expand_does_not_poison_the_product_it_builds():
    # EXPAND(X*(X+Y)**(1/2)*(1+(X+Y)**(1/2))) used to build X*(X+Y)**(1/1), a
    # product of a sum marked as expanded, whose intern key (Fraction(1, 1) == 1)
    # was that of X*(X+Y): every later X*(X+Y) of the session was that term.
    # The names are this test's own, so EXPAND is the first to build the product.
    from formac import coeff, highpow, sym

    x, y = sym("POISON_X"), sym("POISON_Y")
    r = expand(x * (x + y)**Fraction(1, 2) * (1 + (x + y)**Fraction(1, 2)))
    # three terms, by hand: X*(X+Y)**(1/2) + X*(X+Y) = X*(X+Y)**(1/2) + X**2 + X*Y
    assert r is x**2 + x * y + x * (x + y)**Fraction(1, 2)
    assert len(r.args[1]) == 3
    p = x * (x + y)  # built after the EXPAND: the canonical, unexpanded product
    assert not p._xp
    assert coeff(p, x, 2) is num(1)  # was 0, a silent wrong zero
    assert coeff(p, x, 1) is y
    assert highpow(p, x) == 2  # was 1
    assert expand(p) is x**2 + x * y  # was X*(X+Y)**(1/1)

"""Hypothesis properties of the one canonical form, over terms with every head
and every numeric-power shape.

A random term is drawn as a *recipe* (a tree of operations on leaves) and
built from it by formac's constructors, with the operands of every sum and
product in a random order and grouped at random (``add_seq`` of all of them
or ``add`` two at a time; a power ``x**3`` as ``x*x*x`` or ``power(x, 3)``;
``-x`` as ``neg``, ``-1*x`` or ``0-x``).  The leaves are atoms, numbers,
radicals of integers (``12**(2/3)``), ``SQRT`` of numbers, atoms and sums,
fractional powers of atoms and of sums of atoms (``(X+Y)**(1/2)``), symbolic
powers of atoms and of numbers (``X**(2*N+1)``, ``3**N``), ``SIN``/``COS``
and the implicit function ``Q.(T)``, and small terms of
:func:`formac.testing.terms` over the same atoms.  The atoms ``X``, ``Y``, ``Z`` are
positive at the points where values are compared, so every power is real.

Properties:

* the same recipe built in two orders is the same object, and every node of
  it passes :func:`formac.core.check_tree`;
* EXPAND of a product or a sum is EXPAND of the product or sum of the parts'
  EXPANDs (for terms without negative powers of sums);
* a radical of a rational built four ways (one power, its prime factors'
  powers, the power of the root, the root of the power) is one term, and a
  product of symbolic powers of one base, in any grouping, is that base to
  the sum of the exponents;
* after EXPAND, COEFF and REPLACE of related terms (the term times an atom,
  its square, the term with one atom replaced), building the recipe again
  gives the same object, still canonical, and its EXPAND has the same value
  and reassembles from its COEFFs;
* every term made while an example runs passes the canonical check (the
  intern table is looked at after each example).

Values are compared in floats (radicals are irrational) with a relative
tolerance.  Derandomised, as the other property files
(``FORMAC_PROPERTY_SCALE`` multiplies the budgets, ``FORMAC_PROPERTY_RANDOM=1``
draws random examples).
"""

from __future__ import annotations

import functools
import os
import random
from fractions import Fraction
from functools import reduce

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from formac import (
    FormacZeroDivisionError,
    add,
    coeff,
    evaluate,
    expand,
    fn,
    impl,
    mul,
    neg,
    num,
    power,
    replace,
    sub,
    sym,
    testing,
)
from formac.core import check_canonical, check_tree
from formac.core import term as term_module
from formac.core.canon import add_seq, mul_seq
from formac.core.check import check_expanded

SCALE = float(os.environ.get("FORMAC_PROPERTY_SCALE", "1"))
RANDOM = bool(os.environ.get("FORMAC_PROPERTY_RANDOM"))

X, Y, Z, N, T = (sym(n) for n in "XYZNT")
Q_T = impl(sym("Q"), [T])
POINT = {X: Fraction(3, 7), Y: Fraction(5, 3), Z: Fraction(11, 4), N: Fraction(2, 5),
         T: Fraction(1, 3), Q_T: Fraction(7, 5)}
POSITIVE = (X, Y, Z)


def budget(n: int):
    return settings(derandomize=not RANDOM, deadline=None, database=None,
                    max_examples=max(1, int(n * SCALE)),
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# ---- recipes ---------------------------------------------------------------------------

POSITIVE_FRACTIONS = [Fraction(1, 2), Fraction(1, 3), Fraction(2, 3), Fraction(3, 2),
                      Fraction(5, 4)]
FRACTIONS = st.sampled_from([*POSITIVE_FRACTIONS, Fraction(-1, 2), Fraction(-3, 2)])
COEFFS = st.fractions(min_value=-3, max_value=3, max_denominator=3)


# functions with a value wherever their arguments have one (none of LOG, SQRT,
# ASIN, ACOS: the values are compared at one point, where an argument may be
# negative or large), and no new implicit functions (POINT has Q.(T) only)
TESTING_TERMS = testing.terms(
    depth=1, leaves=st.one_of(testing.numbers(bound=3), st.sampled_from((X, Y, Z, N, T, Q_T))),
    functions=("SIN", "COS", "ATAN", "ATAN2", "TANH"),
    operations=("add", "mul", "pow", "neg", "scale", "fn", "sympow"), exponents=(0, 3))


@st.composite
def leaves(draw, negative: bool = True):
    """A leaf; with ``negative`` False, no negative power of a sum."""
    fractions = FRACTIONS if negative else st.sampled_from(POSITIVE_FRACTIONS)
    kind = draw(st.integers(0, 10))
    if kind == 10:  # any small term of formac.testing over the atoms of POINT
        return ("term", draw(TESTING_TERMS))
    if kind == 0:
        return ("atom", draw(st.sampled_from((X, Y, Z, N, Q_T))))
    if kind == 1:
        return ("num", draw(COEFFS))
    if kind == 2:  # a radical of an integer: 12**(2/3)
        return ("radical", draw(st.integers(2, 72)), draw(FRACTIONS))
    if kind == 3:  # SQRT of a number, an atom or a sum of atoms
        return ("sqrt", draw(st.sampled_from([num(draw(st.integers(2, 50))), X, X + Y,
                                              Y + 2 * Z])))
    if kind in (4, 9):  # a fractional power of an atom or of a sum of atoms
        return ("fracpow", draw(st.sampled_from([X, Y, X + Y, X + Z + 1])), draw(fractions))
    if kind == 5:  # a symbolic power of an atom: X**(c*N + d)
        return ("sympow", draw(st.sampled_from(POSITIVE)), draw(st.integers(-2, 2).filter(bool)),
                draw(st.integers(-1, 1)))
    if kind == 6:  # a number to a symbolic power: 3**(c*N)
        return ("numpow", draw(st.integers(2, 6)), draw(st.integers(-2, 2).filter(bool)))
    if kind == 7:
        return ("fn", draw(st.sampled_from(["SIN", "COS"])),
                draw(st.sampled_from([X, T, Q_T, X + Y, 2 * T])))
    return ("atom", draw(st.sampled_from(POSITIVE)))  # (8: the positive atoms again)


def recipes(negative: bool = True):
    """Random recipes; with ``negative`` False, without negative powers of sums
    (a sum under a negative power is a kernel that EXPAND does not cancel
    against the sum's own powers: (A+B)**2*(A+B)**(-3) is (A+B)**(-1), but the
    expanded square times (A+B)**(-3) is a sum of three terms)."""
    return st.recursive(
        leaves(negative),
        lambda kids: st.one_of(
            st.tuples(st.just("add"), st.lists(kids, min_size=2, max_size=3)),
            st.tuples(st.just("mul"), st.lists(kids, min_size=2, max_size=3)),
            st.tuples(st.just("pow"), kids, st.integers(-1 if negative else 0, 3)),
            st.tuples(st.just("neg"), kids),
        ),
        max_leaves=6,
    )


def build(r, rnd: random.Random):
    """The term of recipe ``r``, with operands in an order and grouping drawn
    from ``rnd``."""
    kind = r[0]
    if kind in ("atom", "term"):
        return r[1]
    if kind == "num":
        return num(r[1])
    if kind == "radical":
        return power(num(r[1]), num(r[2]))
    if kind == "sqrt":
        return fn("SQRT", r[1])
    if kind == "fracpow":
        return power(r[1], num(r[2]))
    if kind == "sympow":
        return power(r[1], add(mul(r[2], N), r[3]))
    if kind == "numpow":
        return power(num(r[1]), mul(r[2], N))
    if kind == "fn":
        return fn(r[1], r[2])
    if kind in ("add", "mul"):
        kids = [build(k, rnd) for k in r[1]]
        rnd.shuffle(kids)
        if rnd.random() < 0.5:
            return (add_seq if kind == "add" else mul_seq)(kids)
        return reduce(add if kind == "add" else mul, kids)
    if kind == "pow":
        b, n = build(r[1], rnd), r[2]
        if n >= 2 and rnd.random() < 0.5:
            return mul_seq([b] * n)  # x*x*x is x**3
        return power(b, num(n))
    b = build(r[1], rnd)  # neg
    return rnd.choice([neg, lambda t: mul(-1, t), lambda t: sub(0, t)])(b)


def built(r, seed: int):
    try:
        return build(r, random.Random(seed))
    except FormacZeroDivisionError:  # 0**-1 drawn
        assume(False)


def value(t) -> float:
    return float(evaluate(t, POINT, exact=False))


def close(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


# ---- every term made passes the check --------------------------------------------------

def new_terms_checked(test):
    """Run ``test``, then check every term it put in the intern table."""

    @functools.wraps(test)
    def run(*args, **kwargs):
        before = {id(t) for t in term_module._table.values()}
        test(*args, **kwargs)
        for t in list(term_module._table.values()):
            if id(t) not in before:
                check_canonical(t)

    return run


# ---- properties ------------------------------------------------------------------------

@pytest.mark.slow
@budget(150)
@given(recipes(), st.integers(0, 2**32), st.integers(0, 2**32))
@new_terms_checked
def test_one_recipe_in_any_order_is_one_object(r, seed1, seed2):
    t1 = built(r, seed1)
    t2 = built(r, seed2)
    assert t1 is t2
    check_tree(t1)


@pytest.mark.slow
@budget(100)
@given(recipes(), st.integers(0, 2**32), st.integers(0, 2**32),
       st.sampled_from(POSITIVE), st.sampled_from([Y, Z + 1, X**Fraction(1, 2)]))
@new_terms_checked
def test_related_operations_leave_the_term_canonical(r, seed1, seed2, atom, value_of_atom):
    # first EXPAND, COEFF and REPLACE terms related to the recipe's term (a term
    # they build may be the recipe's, or one of its nodes), then build it again
    t = built(r, seed1)
    try:
        expand(atom * t)
        expand(t * (t + atom))
        coeff(t * (atom + 1), atom, 1)
        check_tree(replace(t, atom, value_of_atom))
    except FormacZeroDivisionError:
        assume(False)
    again = built(r, seed2)
    assert again is t
    check_tree(again)
    # its EXPAND is canonical and expanded, with the same value, and it is the sum
    # of its COEFFs times the powers of an atom
    x = expand(again)
    check_expanded(check_tree(x))
    assert expand(x) is x
    assert close(value(x), value(again))
    members = x.args[1] if x.head == "ADD" else ((x, 1),)
    exps = {0}
    for m, _ in members:
        pairs = m.args[1] if m.head == "MUL" else ((m, 1),)
        exps.update(e for b, e in pairs if b is atom)
    parts = [coeff(again, atom, n) * atom**n for n in sorted(exps)]
    assert expand(add_seq(parts)) is x


@budget(100)
@given(recipes(negative=False), recipes(negative=False), st.integers(0, 2**32))
@new_terms_checked
def test_expand_of_a_product_or_sum_is_that_of_its_expanded_parts(r1, r2, seed):
    a, b = built(r1, seed), built(r2, seed + 1)
    try:
        assert expand(a * b) is expand(expand(a) * expand(b))
        assert expand(a + b) is expand(expand(a) + expand(b))
    except FormacZeroDivisionError:
        assume(False)


def prime_factors(n: int) -> dict:
    """The prime factorisation of ``n`` by trial division (the test's own)."""
    out: dict = {}
    d = 2
    while d * d <= n:
        while n % d == 0:
            out[d] = out.get(d, 0) + 1
            n //= d
        d += 1
    if n > 1:
        out[n] = out.get(n, 0) + 1
    return out


@pytest.mark.slow
@budget(200)
@given(st.integers(1, 5000), st.integers(1, 400), st.integers(-7, 7).filter(bool),
       st.integers(2, 6), st.integers(0, 2**32))
@new_terms_checked
def test_equal_radicals_are_one_term(n, m, p, q, seed):
    # (n/m)**(p/q) built four ways: as one power, as the product of its prime
    # factors' powers, as the p-th power of the q-th root, and the root of the
    # p-th power; all equal, so all one term, in the canonical form
    e = Fraction(p, q)
    base = Fraction(n, m)
    direct = power(num(base), num(e))
    fs = [power(num(b), num(k * e)) for b, k in prime_factors(n).items()]
    fs += [power(num(b), num(-k * e)) for b, k in prime_factors(m).items()]
    random.Random(seed).shuffle(fs)
    assert mul_seq(fs) is direct
    if p > 0:
        assert power(power(num(base), num(Fraction(1, q))), num(p)) is direct
        assert power(num(base**p), num(Fraction(1, q))) is direct
    check_tree(direct)
    assert close(value(direct), float(base) ** float(e))


LINEAR = st.tuples(st.integers(-3, 3), st.integers(-2, 2))  # c*N + d


@budget(150)
@given(st.sampled_from([X, X + Y, fn("SIN", X), X**Fraction(1, 2), num(3), X * Y]),
       st.lists(LINEAR, min_size=1, max_size=4), st.integers(0, 2**32))
@new_terms_checked
def test_like_bases_add_their_exponents(b, exps, seed):
    # b**(c1*N+d1) * b**(c2*N+d2) * ... is b**(sum): one term however it is built
    fs = [power(b, add(mul(c, N), d)) for c, d in exps]
    random.Random(seed).shuffle(fs)
    got = mul_seq(fs)
    total = add_seq([add(mul(c, N), d) for c, d in exps])
    assert got is power(b, total)
    # the numeric part is split off: b**(S + d) is b**d * b**S (3**(N+1) is 3*3**N)
    symbolic = add_seq([mul(c, N) for c, _ in exps])
    assert got is mul(power(b, sum(d for _, d in exps)), power(b, symbolic))
    check_tree(got)
    # grouped two at a time, in any order: the same term
    assert reduce(mul, fs) is got

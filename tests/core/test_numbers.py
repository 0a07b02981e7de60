"""Exact numbers: integer roots, factorisation and the canonical form of radicals.

Every expected value is checked against arithmetic that shares no code with
``formac.core.numbers``: products of the factors multiplied back, primality
by trial division, and ``float`` values of the radicals.
"""

from __future__ import annotations

import math
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from formac.core import numbers
from formac.core.numbers import factorise, int_root, radical

HALF = Fraction(1, 2)


def is_prime_by_trial_division(n: int) -> bool:
    return n >= 2 and all(n % d for d in range(2, math.isqrt(n) + 1))


@pytest.mark.parametrize(("n", "k", "root"), [
    (0, 2, 0), (1, 5, 1), (49, 2, 7), (48, 2, None),
    (10**400, 2, 10**200),  # (no float holds 10**400)
    (2**1100, 11, 2**100), (3**500 + 1, 500, None), (10**40 + 1, 2, None), (-8, 3, None),
])
def test_int_root(n, k, root):
    assert int_root(n, k) == root


@settings(max_examples=300, derandomize=True, database=None)
@given(st.integers(0, 10**30), st.integers(2, 9))
def test_int_root_finds_exact_roots_and_only_those(x, k):
    assert int_root(x**k, k) == x
    if x > 1:
        assert int_root(x**k + 1, k) is None


def test_factorise_every_number_below_5000():
    for n in range(2, 5000):
        f = factorise(n)
        assert math.prod(p**k for p, k in f) == n
        assert all(is_prime_by_trial_division(p) for p, _ in f), n
        assert [p for p, _ in f] == sorted({p for p, _ in f})


@pytest.mark.parametrize(("n", "want"), [
    (2**61 - 1, ((2**61 - 1, 1),)),  # a Mersenne prime (Miller-Rabin)
    (9999991 * (2**61 - 1), ((9999991, 1), (2**61 - 1, 1))),  # (Pollard's rho)
    (10**40 + 1, ((17, 1), (5070721, 1), (5882353, 1), (19721061166646717498359681, 1))),
    (1009**7, ((1009, 7),)),  # a perfect power of a prime above the trial divisors
    (3**500, ((3, 500),)),
])
def test_factorise_large_numbers(n, want):
    assert factorise(n) == want
    assert math.prod(p**k for p, k in want) == n
    assert all(is_prime_by_trial_division(p) for p, _ in want if p < 10**12)


def test_a_composite_rho_cannot_split_is_kept_whole():
    # two primes above 10**12: beyond Pollard's rho's step limit, kept as one factor
    p, q = 10**12 + 39, 10**12 + 61
    assert all(pow(2, m - 1, m) == 1 for m in (p, q))  # (Fermat: both are probable primes)
    assert factorise(p * q) == ((p * q, 1),)


@pytest.mark.parametrize(("base", "exp", "coeff", "pairs"), [
    # worked by hand: 8 = 2**3, 8**(1/2) = 2**(3/2) = 2 * 2**(1/2)
    (8, HALF, 2, ((2, HALF),)),
    # 4**(1/4) = (2**2)**(1/4) = 2**(1/2)
    (4, Fraction(1, 4), 1, ((2, HALF),)),
    # 24 = 2**3 * 3: 24**(1/2) = 2 * 2**(1/2) * 3**(1/2)
    (24, HALF, 2, ((2, HALF), (3, HALF))),
    # 12**(-1/2) = 2**-1 * 3**(-1/2) = 3**(1/2) / 6
    (12, Fraction(-1, 2), Fraction(1, 6), ((3, HALF),)),
    # (2/3)**(1/2) = 2**(1/2) * 3**(-1/2) = 2**(1/2) * 3**(1/2) / 3
    (Fraction(2, 3), HALF, Fraction(1, 3), ((2, HALF), (3, HALF))),
    # 72**(5/6) = 2**(15/6) * 3**(10/6) = 2**2 * 2**(1/2) * 3 * 3**(2/3)
    (72, Fraction(5, 6), 12, ((2, HALF), (3, Fraction(2, 3)))),
    # principal values: (-4)**(1/2) = 2 * (-1)**(1/2); (-1)**(3/2) = -(-1)**(1/2)
    (-4, HALF, 2, ((-1, HALF),)),
    (-1, Fraction(3, 2), -1, ((-1, HALF),)),
    (-8, Fraction(1, 3), 2, ((-1, Fraction(1, 3)),)),
])
def test_radical_by_hand(base, exp, coeff, pairs):
    assert radical(base, exp) == (coeff, pairs)


def _principal(base, exp) -> complex:
    return complex(base) ** float(exp)


@pytest.mark.slow
@settings(max_examples=300, derandomize=True, database=None)
@given(st.fractions(min_value=-400, max_value=400, max_denominator=50).filter(lambda v: v != 0),
       st.fractions(min_value=-4, max_value=4, max_denominator=6).filter(
           lambda e: e.denominator != 1))
def test_radical_is_the_principal_value_in_canonical_form(base, exp):
    coeff, pairs = radical(base, exp)
    value = complex(coeff)
    for b, f in pairs:
        assert b == -1 or is_prime_by_trial_division(b)
        assert type(f) is Fraction and 0 < f < 1
        value *= _principal(b, f)
    assert [b for b, _ in pairs] == sorted({b for b, _ in pairs})
    want = _principal(base, exp)
    assert abs(value - want) <= 1e-9 * abs(want)


def test_power_of_a_negative_float_is_not_folded_to_a_complex():
    # (-2.0)**0.5 is complex in Python: left to the caller, as for exact numbers
    assert numbers.power(-2.0, HALF) is None
    assert numbers.power(-2.0, 0.5) is None
    assert numbers.power(-2.0, 2) == 4.0


def test_radical_of_zero():
    from formac import FormacZeroDivisionError

    assert radical(0, HALF) == (0, ())
    with pytest.raises(FormacZeroDivisionError):
        radical(0, -HALF)

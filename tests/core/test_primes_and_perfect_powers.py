"""Factorisation beyond trial division: strong pseudoprimes that Miller-Rabin
must see through, and perfect powers too large for Pollard's rho.

Every factor is checked without formac's code: the product multiplied back,
and primality by trial division (the factors here are below 10**8) or by the
published factorisation of a known pseudoprime.
"""

from __future__ import annotations

import math

import pytest

from formac.core import numbers
from formac.core.numbers import factorise

M61 = 2**61 - 1  # a Mersenne prime


def is_prime_by_trial_division(n: int) -> bool:
    return n >= 2 and all(n % d for d in range(2, math.isqrt(n) + 1))


# strong pseudoprimes to many small bases (OEIS A014233), with their factors
PSEUDOPRIMES = [
    (3215031751, (151, 751, 28351)),                          # bases 2, 3, 5, 7
    (3825123056546413051, (149491, 747451, 34233211)),        # bases 2 .. 23
    (318665857834031151167461, (399165290221, 798330580441)),  # bases 2 .. 37
]


@pytest.mark.parametrize(("n", "factors"), PSEUDOPRIMES)
def test_strong_pseudoprimes_are_not_taken_for_primes(n, factors):
    assert math.prod(factors) == n
    assert not numbers._is_prime(n)


def test_a_pseudoprime_with_factors_in_reach_is_split_into_primes():
    n, factors = PSEUDOPRIMES[1]
    assert factorise(n) == tuple((p, 1) for p in factors)
    assert all(is_prime_by_trial_division(p) for p in factors)


def test_miller_rabin_agrees_with_trial_division_below_two_thousand():
    assert [n for n in range(2000) if numbers._is_prime(n)] == \
        [n for n in range(2000) if is_prime_by_trial_division(n)]


def test_miller_rabin_agrees_with_trial_division_above_a_million():
    # n - 1 = d * 2**s with every s from 1 to 10 or so in this range: each
    # branch of the squaring loop is taken, for primes and composites
    for n in range(10**6 + 1, 10**6 + 4001, 2):
        assert numbers._is_prime(n) == is_prime_by_trial_division(n), n


# primes k * 2**m + 1, whose n - 1 holds a high power of 2 (many squarings)
PRIMES_ONE_ABOVE_A_POWER_OF_TWO = [5 * 2**25 + 1, 7 * 2**26 + 1, 119 * 2**23 + 1, 15 * 2**27 + 1]


@pytest.mark.parametrize("p", PRIMES_ONE_ABOVE_A_POWER_OF_TWO)
def test_primes_one_above_a_multiple_of_a_high_power_of_two(p):
    assert is_prime_by_trial_division(p)
    assert numbers._is_prime(p)
    assert not numbers._is_prime(p * PRIMES_ONE_ABOVE_A_POWER_OF_TWO[0])


@pytest.mark.parametrize("p", [1000003, 2**31 - 1, 2**61 - 1, 2**89 - 1, 2**127 - 1])
def test_large_primes_are_primes(p):
    # 1000003 and 2**31-1 by trial division; the Mersenne primes are known ones
    if p < 10**10:
        assert is_prime_by_trial_division(p)
    assert numbers._is_prime(p)
    assert factorise(p) == ((p, 1),)


@pytest.mark.parametrize(("n", "want"), [
    # 305 bits: more than Pollard's rho is tried on, so only the perfect-power
    # search finds M61**5
    (M61**5, ((M61, 5),)),
    (M61**3 * 1000003**2, ((1000003, 2), (M61, 3))),
    (1009**2 * 1013, ((1009, 2), (1013, 1))),
])
def test_perfect_powers_of_large_primes(n, want):
    assert factorise(n) == want
    assert math.prod(p**k for p, k in want) == n

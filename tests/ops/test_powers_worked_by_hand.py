"""Powers through the operations, worked by hand: derivatives of symbolic
powers, coefficients of powered monomials after EXPAND, denominators with
repeated factors and negative fractional powers of numbers.

Each expected form is written out from the rule of calculus or arithmetic it
illustrates (the comment gives the working); where a value is exact it is also
checked at a point against the formula evaluated by hand.
"""

from __future__ import annotations

import math
from fractions import Fraction

import pytest

from formac import coeff, denominator, deriv, evaluate, expand, highpow, lowpow, numerator, parse
from formac.core.numbers import radical

P = parse


# ---- d(b**e) = b**e * (de*LOG(b) + e*db/b) --------------------------------------------

@pytest.mark.parametrize(("expr", "var", "expected"), [
    ("X**N", "X", "N*X**(N-1)"),                          # the power rule, exponent free of X
    ("X**N", "N", "X**N*LOG(X)"),                          # the exponential rule, base free of N
    ("X**X", "X", "X**X*(LOG(X)+1)"),                      # both at once
    ("(X**2+1)**N", "X", "2*N*X*(X**2+1)**(N-1)"),         # chain rule through the base
    ("A**(B*X)", "X", "B*LOG(A)*A**(B*X)"),                # chain rule through the exponent
    ("X**N*X**M", "X", "(M+N)*X**(M+N-1)"),                # merged exponents differentiate as one
    ("SIN(X)**N", "X", "N*COS(X)*SIN(X)**(N-1)"),
    ("X**(N+1)", "X", "N*X**N + X**N"),                    # (X*X**N)' = X**N + X*N*X**(N-1)
    ("A*X**N", "B", "0"),                                  # free of the variable
])
def test_derivatives_of_symbolic_powers(expr, var, expected):
    assert deriv(P(expr), P(var)) is P(expected)


def test_second_derivatives_of_a_symbolic_power():
    # d2/dX2 X**N = N*(N-1)*X**(N-2); d2/dN2 X**N = LOG(X)**2*X**N
    assert deriv(P("X**N"), P("X"), 2) is P("N**2*X**(N-2) - N*X**(N-2)")
    assert deriv(P("X**N"), P("N"), 2) is P("LOG(X)**2*X**N")
    # at X = 4, N = 1/2: N*(N-1)*X**(N-2) = (1/2)*(-1/2)*4**(-3/2) = -1/32
    point = {"X": 4, "N": Fraction(1, 2)}
    assert evaluate(deriv(P("X**N"), P("X"), 2), point) == Fraction(-1, 32)
    # the mixed derivative d/dN d/dX X**N = X**(N-1) * (1 + N*LOG(X))
    assert evaluate(deriv(P("X**N"), P("X"), 1, P("N"), 1), point) == pytest.approx(
        4 ** -0.5 * (1 + 0.5 * math.log(4)), rel=1e-14)


def test_the_derivative_of_a_symbolic_power_has_the_value_of_the_formula():
    # d/dX (X**2+1)**N at X = 1, N = 1/2: 2*N*X*(X**2+1)**(N-1) = 2**(-1/2)
    got = evaluate(deriv(P("(X**2+1)**N"), P("X")), {"X": 1, "N": Fraction(1, 2)})
    assert got == pytest.approx(2 ** -0.5, rel=1e-14)
    # d/dX X**X at X = 2: 4*(LOG(2)+1)
    assert evaluate(deriv(P("X**X"), P("X")), {"X": 2}) == pytest.approx(4 * (math.log(2) + 1))


# ---- COEFF, HIGHPOW and LOWPOW of powered monomials ------------------------------------

@pytest.mark.parametrize(("expr", "kernel", "n", "expected"), [
    ("(2*A**2*B)**3 + A", "A", 6, "8*B**3"),          # (2 A**2 B)**3 = 8 A**6 B**3
    ("(2*A**2*B)**3 + A", "A", 1, "1"),
    ("(2*A**2*B)**3 + A", "B", 3, "8*A**6"),
    ("(A**2*B + C)**2", "A", 4, "B**2"),              # A**4 B**2 + 2 A**2 B C + C**2
    ("(A**2*B + C)**2", "A", 2, "2*B*C"),
    ("(A**2*B + C)**2", "A", 0, "C**2"),
    ("(A**2*B + C)**2", "B", 1, "2*A**2*C"),
    ("(A**2 + B)**3", "A", 4, "3*B"),                 # A**6 + 3 A**4 B + 3 A**2 B**2 + B**3
    ("(A**2 + B)**3", "A", 3, "0"),
    ("(A*B**2)**3*(1 + A)", "B", 6, "A**3 + A**4"),
    ("(X**(1/2) + 1)**2", "X", 1, "1"),               # 1 + 2 X**(1/2) + X
    ("(A**-1 + B)**2", "A", -2, "1"),                 # A**-2 + 2 A**-1 B + B**2
    ("(A**-1 + B)**2", "A", -1, "2*B"),
])
def test_coefficients_of_powered_monomials(expr, kernel, n, expected):
    assert coeff(P(expr), P(kernel), n) is P(expected)
    # the same question of the expanded form, read off directly
    assert coeff(expand(P(expr)), P(kernel), n) is P(expected)


def test_coefficient_of_a_kernel_power_given_as_the_second_argument():
    assert coeff(P("(A**2 + B)**3"), P("A**2")) is P("3*B**2")
    assert coeff(P("(A**2 + B)**3"), P("A**4")) is P("3*B")


@pytest.mark.parametrize(("expr", "kernel", "high", "low"), [
    ("(2*A**2*B)**3 + A", "A", 6, 1),
    ("(2*A**2*B)**3 + A", "B", 3, 0),
    ("(A*B**2)**3*(1 + A)", "B", 6, 6),
    ("(A**-1 + B)**2", "A", 0, -2),
    ("(A**2 + B)**3 - B**3", "A", 6, 2),
])
def test_highest_and_lowest_powers_of_powered_monomials(expr, kernel, high, low):
    for e in (P(expr), expand(P(expr))):
        assert highpow(e, P(kernel)) == high
        assert lowpow(e, P(kernel)) == low


# ---- DEN with repeated factors: each factor at its highest power ----------------------

@pytest.mark.parametrize(("expr", "den", "num"), [
    ("1/X**2 + 1/X**3", "X**3", "X + 1"),
    ("1/(X**2*Y) + 1/(X*Y**3)", "X**2*Y**3", "Y**2 + X"),
    ("1/(2*X**2) + 1/(3*X)", "6*X**2", "3 + 2*X"),
    ("A/(X+1)**2 + B/(X+1)**3 + C/(X*(X+1))", "X*(X+1)**3", "A*X*(X+1) + B*X + C*(X+1)**2"),
    ("X**(-1/2) + X**(-3/2)", "X**(3/2)", "X + 1"),
    ("1/X**2 + 1/X**2*Y", "X**2", "1 + Y"),
    ("3/X**2", "X**2", "3"),
    # numbers and single products: the coefficient's denominator, negative exponents only
    ("1/3", "3", "1"),
    ("5", "1", "5"),
    ("0.5", "1", "0.5"),                             # a float has no exact denominator
    ("A/(3*B)", "3*B", "A"),
    ("2.5*A/B", "B", "2.5*A"),
    ("X**(1/2)/Y", "Y", "X**(1/2)"),                 # a positive fractional exponent stays up
    ("X**(-1/2)*Y**(1/3)/2", "2*X**(1/2)", "Y**(1/3)"),
    ("0.5*A + 1/B", "B", "1 + 0.5*A*B"),
    ("A/3 + 0.25*B", "3", "A + 0.75*B"),
    ("1.5 + 1/B", "B", "1 + 1.5*B"),                # a float constant has no denominator
])
def test_denominators_with_repeated_factors(expr, den, num):
    e = P(expr)
    assert denominator(e) is P(den)
    assert numerator(e) is P(num)


def test_numerator_over_denominator_at_a_point():
    e = P("A/(X+1)**2 + B/(X+1)**3 + C/(X*(X+1))")
    point = {"A": 2, "B": -1, "C": Fraction(1, 3), "X": Fraction(1, 2)}
    # by hand: 2/(9/4) - 1/(27/8) + (1/3)/(3/4) = 8/9 - 8/27 + 4/9 = 28/27
    assert evaluate(e, point) == Fraction(28, 27)
    assert evaluate(numerator(e), point) / evaluate(denominator(e), point) == Fraction(28, 27)


# ---- negative fractional powers of numbers ---------------------------------------------

@pytest.mark.parametrize(("text", "expected"), [
    ("8**(-2/3)", "1/4"),
    ("(1/8)**(-2/3)", "4"),
    ("(4/9)**(-3/2)", "27/8"),
    ("4**(-1/2)", "1/2"),
    ("2**(-1/2)", "2**(1/2)/2"),                     # 2**(-1/2) = 2**(1/2) / 2
    ("12**(-1/2)", "3**(1/2)/6"),                    # (4*3)**(-1/2) = 3**(1/2) / (2*3)
    ("(2/3)**(-1/2)", "2**(1/2)*3**(1/2)/2"),        # (3/2)**(1/2) = 3**(1/2)*2**(1/2)/2
    ("18**(-3/4)", "2**(1/4)*3**(1/2)/18"),          # 2**(-3/4) * 3**(-3/2)
    ("(-8)**(-1/3)", "-(-1)**(2/3)/2"),              # (-1)**(-1/3) = (-1)**-1 * (-1)**(2/3)
])
def test_negative_fractional_powers_of_numbers(text, expected):
    assert P(text) is P(expected)


@pytest.mark.parametrize(("base", "exp"), [
    (8, Fraction(-2, 3)), (12, Fraction(-1, 2)), (Fraction(2, 3), Fraction(-1, 2)),
    (18, Fraction(-3, 4)), (-8, Fraction(-1, 3)), (Fraction(-27, 4), Fraction(-5, 6)),
    (72, Fraction(-7, 4)),
])
def test_radicals_of_negative_exponents_are_the_principal_values(base, exp):
    c, pairs = radical(base, exp)
    value = complex(c)
    for b, f in pairs:
        assert 0 < f < 1
        value *= complex(b) ** float(f)
    want = complex(base) ** float(exp)  # Python's principal value, no shared code
    assert abs(value - want) <= 1e-12 * abs(want)

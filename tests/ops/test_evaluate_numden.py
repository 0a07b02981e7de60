"""EVAL, NUM and DEN on hand-worked examples."""

import math
from fractions import Fraction

import pytest

from formac import FormacEvalError, denominator, evaluate, numerator, parse


def test_exact_evaluation():
    # 2**2 + 1/3 = 13/3
    assert evaluate(parse("A**2+B/3"), {"A": 2, "B": 1}) == Fraction(13, 3)
    assert evaluate(parse("(A+B)**3"), {"A": Fraction(1, 2), "B": Fraction(1, 2)}) == 1


def test_function_values_are_floats():
    v = evaluate(parse("SIN(X)**2+COS(X)**2"), {"X": Fraction(7, 5)})
    assert v == pytest.approx(1.0, rel=1e-15)
    assert evaluate(parse("EXP(LOG(X))"), {"X": 3}) == pytest.approx(3.0)
    assert evaluate(parse("ATAN(1)*4"), {}) == pytest.approx(math.pi)


def test_atan2_takes_y_then_x():
    # the angle of the point (x, y) = (-1, 1) is 3 pi/4, of (-1, -1) -3 pi/4, of (0, 1) pi/2
    assert evaluate(parse("ATAN2(Y, X)"), {"X": -1, "Y": 1}) == pytest.approx(3 * math.pi / 4)
    assert evaluate(parse("ATAN2(Y, X)"), {"X": -1, "Y": -1}) == pytest.approx(-3 * math.pi / 4)
    assert evaluate(parse("ATAN2(1, 0)"), {}) == pytest.approx(math.pi / 2)


def test_implicit_functions_take_values_too():
    assert evaluate(parse("2*Q(1).(T)+Q.(T)"), {parse("Q(1).(T)"): 3, parse("Q.(T)"): 1}) == 7


def test_missing_value():
    with pytest.raises(FormacEvalError, match="no value given for B"):
        evaluate(parse("A+B"), {"A": 1})


def test_num_den():
    assert numerator(parse("A/B")) is parse("A")
    assert denominator(parse("A/B")) is parse("B")
    # 1/2 + A/(3B) = (3B + 2A) / (6B)
    e = parse("1/2 + A/(3*B)")
    assert denominator(e) is parse("6*B")
    assert numerator(e) is parse("3*B + 2*A")
    assert denominator(parse("A+B")) is parse("1")
    assert denominator(parse("1/(A+B)**2 + C")) is parse("(A+B)**2")


def test_exact_wherever_the_value_is_exact():
    # a function at an exact point with an exact value gives that value, exactly
    assert evaluate(parse("COS(0)")) == 1 and type(evaluate(parse("COS(0)"))) is int
    assert evaluate(parse("COS(X)+SIN(X)+EXP(X)"), {"X": 0}) == 2
    assert type(evaluate(parse("COS(X)"), {"X": 0})) is int
    assert evaluate(parse("ABS(X)"), {"X": Fraction(-2, 3)}) == Fraction(2, 3)
    assert evaluate(parse("LOG(X)+ACOS(X)"), {"X": 1}) == 0
    # SQRT is the power 1/2: exact at perfect squares, a float elsewhere
    assert evaluate(parse("SQRT(4)")) == 2 and type(evaluate(parse("SQRT(4)"))) is int
    assert evaluate(parse("SQRT(X)"), {"X": Fraction(9, 4)}) == Fraction(3, 2)
    assert evaluate(parse("SQRT(X)"), {"X": 2}) == pytest.approx(math.sqrt(2))
    # where the value is irrational: a float; exact=False: floats throughout
    assert type(evaluate(parse("COS(X)"), {"X": 1})) is float
    assert evaluate(parse("COS(X)"), {"X": 0}, exact=False) == 1.0
    assert type(evaluate(parse("COS(X)"), {"X": 0}, exact=False)) is float


@pytest.mark.parametrize(("text", "num_want", "den_want"), [
    # radicals are in canonical form, denominators rationalised:
    # 1/2**(1/2) = 2**(1/2)/2, and 3/8**(1/2) = 3/(2*2**(1/2)) = 3*2**(1/2)/4
    ("1/SQRT(2)", "2**(1/2)", "2"),
    ("3/8**(1/2)", "3*2**(1/2)", "4"),
    # a fractional power of a kernel with a negative exponent is in the denominator
    ("X**(-1/2)", "1", "X**(1/2)"),
    ("A/(2*SQRT(X))", "A", "2*X**(1/2)"),
    # 1 + s**(-3/2) over the common denominator s**(3/2)
    ("1+(A+B)**(-3/2)", "1+(A+B)**(3/2)", "(A+B)**(3/2)"),
])
def test_num_den_of_radicals(text, num_want, den_want):
    e = parse(text)
    n, d = numerator(e), denominator(e)
    assert n is parse(num_want) and d is parse(den_want)
    # independently: NUM/DEN is the value of E, at a point where the roots are real
    point = {"A": Fraction(3, 2), "B": Fraction(5, 7), "X": Fraction(7, 3)}
    assert evaluate(n, point) / evaluate(d, point) == pytest.approx(evaluate(e, point))

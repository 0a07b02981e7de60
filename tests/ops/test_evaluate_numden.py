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

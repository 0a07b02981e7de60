"""The validation helpers: exact output times, numbers, switches."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from formac.numeric import validate


def test_exact_times_are_decimal_multiples():
    t = validate.exact_times(0.1, 1.0)
    assert t.tolist() == [float(k * Fraction("0.1")) for k in range(11)]
    assert t[3] == 0.3 and np.sum(np.full(3, 0.1)) != 0.3  # an accumulated sum is not
    assert validate.exact_times(0.25, 1.1).tolist() == [0, 0.25, 0.5, 0.75, 1.0, 1.1]
    assert validate.exact_times(1.0, 3.0).tolist() == [0.0, 1.0, 2.0, 3.0]


def test_output_times():
    assert validate.output_times(2.5, None, None).tolist() == [0.0, 1.0, 2.0, 2.5]
    with pytest.raises(ValueError, match="`t_eval` must lie within"):
        validate.output_times(1.0, None, [0.0, 2.0])
    with pytest.raises(ValueError, match="`output_step`"):
        validate.output_times(1.0, -0.1, None)


@pytest.mark.parametrize("v", [True, "1", float("nan"), float("inf"), None, [1.0]])
def test_number_refuses(v):
    with pytest.raises(ValueError, match="`x` must be"):
        validate.number("x", v)


def test_number_ranges():
    assert validate.number("x", 3) == 3.0
    with pytest.raises(ValueError, match="positive"):
        validate.number("x", 0.0, positive=True)
    with pytest.raises(ValueError, match="at least 1"):
        validate.number("x", 0.5, minimum=1.0)
    with pytest.raises(ValueError, match="`n` must be an integer"):
        validate.integer("n", 2.0)


def test_switches():
    assert validate.switches([(1.0, {"F": 2})], 5.0) == [(1.0, {"F": 2})]
    for bad in ([(6.0, {})], [(2.0, {}), (1.0, {})], [(1.0, 3)], [1.0], 7):
        with pytest.raises(ValueError, match="`switches`"):
            validate.switches(bad, 5.0)


@given(st.integers(1, 999), st.integers(1, 4), st.integers(1, 200))
def test_exact_times_are_the_decimal_multiples(digits, scale, count):
    step = digits / 10**scale  # a decimal step such as 0.125 or 0.7
    t_end = float(Fraction(str(step)) * count)
    t = validate.exact_times(step, t_end)
    assert t.size == count + 1 and t[-1] == t_end
    assert all(t[k] == float(k * Fraction(str(step))) for k in range(count + 1))

"""Schedules: tables (step, linear), windows, breakpoints, affine pieces, errors."""

import numpy as np
import pytest

from formac.numeric.schedule import Schedule


def test_a_constant_acts_in_its_windows_only():
    s = Schedule(2.5, on=[[1.0, 2.0], [3.0, 4.0]])
    assert [float(s(t)) for t in (0.5, 1.0, 1.5, 2.0, 3.5, 4.0)] == [0, 2.5, 2.5, 0, 2.5, 0]
    assert s.breakpoints() == [1.0, 2.0, 3.0, 4.0] and s.size is None


def test_tables_step_and_linear():
    step = Schedule(times=[0, 1, 3], values=[1.0, 3.0, -1.0], interpolation="step")
    lin = Schedule(times=[0, 1, 3], values=[1.0, 3.0, -1.0])
    assert [float(step(t)) for t in (-1, 0.5, 1, 2.9, 5)] == [1, 1, 3, 3, -1]
    assert [float(lin(t)) for t in (-1, 0.5, 1, 2, 5)] == [1, 2, 3, 1, -1]
    a, b = lin.affine(1.0, 3.0)  # 3 - 2 (t - 1)
    assert (float(a), float(b)) == (5.0, -2.0)
    assert lin.breakpoints() == [0.0, 1.0, 3.0]


def test_a_vector_schedule():
    s = Schedule(times=[0, 2], values=[[0, 0, 1], [2, 0, 0]])
    assert s.size == 3
    np.testing.assert_allclose(s(1.0), [1.0, 0.0, 0.5])


@pytest.mark.parametrize(("kwargs", "name"), [
    ({}, "value"),
    ({"value": 1.0, "times": [0, 1], "values": [1, 2]}, "value"),
    ({"times": [0, 1]}, "value"),
    ({"times": [0, 1, 0.5], "values": [1, 2, 3]}, "times"),
    ({"times": [0, 1], "values": [1, 2, 3]}, "values"),
    ({"times": [0, 1], "values": [1, np.nan]}, "values"),
    ({"value": 1.0, "interpolation": "cubic"}, "interpolation"),
    ({"value": 1.0, "on": [[2, 1]]}, "on"),
    ({"value": 1.0, "on": [[0, 2], [1, 3]]}, "on"),
    ({"value": [1.0, np.inf]}, "value"),
])
def test_bad_schedules_are_named(kwargs, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        Schedule(**kwargs)

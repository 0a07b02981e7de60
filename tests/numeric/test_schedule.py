"""Schedules: tables (step, linear), windows, breakpoints, affine pieces, errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from formac.numeric.schedule import Schedule


def test_a_constant_acts_in_its_windows_only():
    s = Schedule(2.5, on=[[1.0, 2.0], [3.0, 4.0]])
    assert [float(s(t)) for t in (0.5, 1.0, 1.5, 2.0, 3.5, 4.0)] == [0, 2.5, 2.5, 0, 2.5, 0]
    assert s.breakpoints() == [1.0, 2.0, 3.0, 4.0] and s.size is None


def test_tables_step_and_linear():
    step = Schedule(times=[0, 1, 3], values=[1.0, 3.0, -1.0], interpolation="step")
    lin = Schedule(times=[0, 1, 3], values=[1.0, 3.0, -1.0])
    assert [float(step(t)) for t in (-1, 0.5, 1, 2.9, 5)] == [1, 1, 3, 3, -1]
    # by hand: each value held until the next knot, the new value at the knot,
    # the first value before the first knot and the last after the last
    assert [float(step(t)) for t in (0, 0.999, 3, 1e9, -1e9)] == [1, 1, -1, -1, 1]
    assert [float(v) for v in step.affine(1.0, 3.0)] == [3.0, 0.0]  # held: no slope
    assert [float(v) for v in step.affine(-2.0, 0.0)] == [1.0, 0.0]
    assert [float(v) for v in step.affine(3.0, 7.0)] == [-1.0, 0.0]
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


@st.composite
def schedules(draw):
    n = draw(st.integers(1, 5))
    times = sorted(draw(st.sets(st.integers(0, 40), min_size=n, max_size=n)))
    values = draw(st.lists(st.integers(-9, 9), min_size=n, max_size=n))
    starts = sorted(draw(st.sets(st.integers(0, 40), max_size=4)))
    on = [[a / 4, a / 4 + draw(st.integers(1, 3)) / 8] for a in starts]
    on = [w for i, w in enumerate(on) if i == 0 or w[0] >= on[i - 1][1]]
    kind = draw(st.sampled_from(["step", "linear"]))
    return Schedule(times=[t / 4 for t in times], values=values, interpolation=kind,
                    on=on or None)


@settings(max_examples=200, deadline=None)
@given(schedules(), st.floats(0.0, 12.0))
def test_the_value_is_affine_between_breakpoints(s, t):
    edges = [-1.0, *s.breakpoints(), 20.0]
    i = max(k for k, e in enumerate(edges) if e <= t)
    ta, tb = edges[i], edges[i + 1]
    a, b = s.affine(ta, tb)
    assert float(s(t)) == pytest.approx(float(a + b * t), abs=1e-9)
    # and by hand: 0 outside the windows, else the table's value
    if s.on and not any(lo <= t < hi for lo, hi in s.on):
        assert float(s(t)) == 0.0
    else:
        times, values = s.times.tolist(), s.values.tolist()
        j = max([k for k, x in enumerate(times) if x <= t], default=0)
        if t <= times[0] or j == len(times) - 1 or s.interpolation == "step":
            expected = values[j]
        else:
            w = (t - times[j]) / (times[j + 1] - times[j])
            expected = values[j] + w * (values[j + 1] - values[j])
        assert float(s(t)) == pytest.approx(expected, abs=1e-9)

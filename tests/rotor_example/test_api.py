"""The rotor's Python API as a new user meets it: partial parameters over the
paper's, output times beyond the end refused by name, docstrings with fields,
units and shapes, and messages that show plain Python numbers."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_example import load_model
from rotor_example.model import RotorModel, SimulationResult
from rotor_example.params import PAPER_PARAMS


@pytest.fixture(scope="module")
def rotor():
    return load_model()


def test_partial_params_are_over_the_papers(rotor):
    same = rotor.simulate({"MB": 500}, t_end=1.0)  # the paper's MB: the paper's run
    paper = rotor.simulate(t_end=1.0)
    assert np.array_equal(same.y, paper.y)
    lighter = rotor.simulate({"MB": 450}, t_end=1.0)
    full = rotor.simulate(dict(PAPER_PARAMS, MB=450.0), t_end=1.0)
    assert np.array_equal(lighter.y, full.y) and not np.array_equal(lighter.y, paper.y)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) MASS"):
        rotor.simulate({"MASS": 1.0}, t_end=1.0)


def test_t_eval_beyond_t_end_is_an_error_naming_it(rotor):
    with pytest.raises(ValueError, match=r"`t_eval` must lie within \[0, 2\]"):
        rotor.simulate(t_end=2.0, t_eval=[0.0, 1.0, 3.0])


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"t_end": np.float64(-2.0)}, "`t_end` must be a positive finite number, got -2.0"),
    ({"rtol": np.float64(np.inf)}, "`rtol` must be a positive finite number, got inf"),
    ({"t_end": np.float32(0.0)}, "`t_end` must be a positive finite number, got 0.0"),
    ({"u0": [np.float64(1.0)] * 6 + [np.float64(np.nan)]},
     "`u0` must be finite, got [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, nan]"),
    ({"params": {"R": np.array([0.0, np.inf, 1.0])}}, "`R` must be finite, got [0.0, inf, 1.0]"),
])
def test_messages_show_plain_numbers(rotor, kwargs, message):
    with pytest.raises(ValueError) as info:
        rotor.simulate(**kwargs)
    assert str(info.value) == message and "np." not in str(info.value)


def test_the_docstrings_list_fields_units_and_shapes():
    doc = SimulationResult.__doc__
    for entry in ("``t`` : (m,), s", "``q`` : (m,), rad", "``u`` : (7, m)", "rad/s", "m/s",
                  "``quat`` : (4, m)", "``x`` : (3, m), m", "``theta`` : (m,), rad",
                  "``K`` : (m,), N-m", "``H`` : (m,), kg-m^2/s", "``work`` : dict"):
        assert entry in doc, entry
    doc = RotorModel.simulate.__doc__
    for entry in ("params : dict", "over :data:`PAPER_PARAMS`", "t_end : float", "rad",
                  "t_eval : array_like", "naming ``t_eval``", "Returns"):
        assert entry in doc, entry

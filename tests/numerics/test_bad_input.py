"""Bad input is a named ValueError before the first step.

NaN or inf in the parameters or the initial state, negative masses, inertia
that no rigid body has (a non-positive moment, or one larger than the sum of
the other two), t_end <= 0, rtol <= 0 and the like: the rotor model's
``simulate`` (every option of the general one, in the rotor's names) raises
``ValueError`` whose message names the
argument in backticks, and the right-hand side is never evaluated.
"""

import math
import re

import pytest

from rotor_example.params import PAPER_PARAMS

NAN, INF = math.nan, math.inf


@pytest.fixture
def calls(model, monkeypatch):
    """Counts the evaluations of the model's generated code."""
    seen = []
    code = model.model.code
    for name in ("rhs", "outputs", "batch_rhs", "batch_outputs", "function"):
        real = getattr(code, name)

        def counted(*args, _real=real, _name=name, **kwargs):
            seen.append(_name)
            return _real(*args, **kwargs)

        monkeypatch.setattr(code, name, counted)
    return seen


PARAM_CASES = [
    ({"MB": NAN}, "MB"),
    ({"MR": INF}, "MR"),
    ({"BETA": (110.0, NAN, 90.0)}, "BETA"),
    ({"RHO": (INF, 45.0, 10.0)}, "RHO"),
    ({"R": (0.0, -INF, 0.0)}, "R"),
    ({"F": (NAN, 0.0, 0.0)}, "F"),
    ({"T": (0.0, 0.0, INF)}, "T"),
    ({"MB": -500.0}, "MB"),
    ({"MB": 0.0}, "MB"),
    ({"MR": -1.0}, "MR"),
    ({"BETA": (110.0, 0.0, 90.0)}, "BETA"),
    ({"BETA": (-110.0, 100.0, 90.0)}, "BETA"),
    ({"BETA": (1.0, 1.0, 5.0)}, "BETA"),  # positive but no rigid body has it
    ({"RHO": (-50.0, 45.0, 10.0)}, "RHO"),
    ({"RHO": (100.0, 45.0, 10.0)}, "RHO"),
]

STATE_CASES = [
    ({"q0": NAN}, "q0"),
    ({"q0": INF}, "q0"),
    ({"u0": (0, 0, NAN, 1, 0, 0, 0)}, "u0"),
    ({"u0": (0, 0, 0, INF, 0, 0, 0)}, "u0"),
    ({"u0": (0, 0, 0, 1)}, "u0"),
    ({"quat0": (0, 0, NAN, 1)}, "quat0"),
    ({"quat0": (0, 0, 0, 2)}, "quat0"),
    ({"x0": (INF, 0, 0)}, "x0"),
]

RUN_CASES = [
    ({"t_end": -1.0}, "t_end"),
    ({"t_end": 0.0}, "t_end"),
    ({"t_end": NAN}, "t_end"),
    ({"t_end": INF}, "t_end"),
    ({"rtol": 0.0}, "rtol"),
    ({"rtol": -1e-6}, "rtol"),
    ({"rtol": NAN}, "rtol"),
    ({"atol": -1.0}, "atol"),
    ({"method": "EULER"}, "method"),
    ({"method": "RK4"}, "step"),
    ({"method": "RK4", "step": 0.0}, "step"),
    ({"method": "LieRK4", "step": -0.1}, "step"),
    ({"step": 0.1}, "step"),
    ({"t_eval": [0.0, 200.0]}, "t_eval"),
    ({"t_eval": [1.0, 0.5]}, "t_eval"),
    ({"switches": [(150.0, {"T": (0, 0, 1)})]}, "switches"),
    ({"switches": [(5.0, {"T": (0, 0, NAN)})]}, "T"),
    ({"switches": [(5.0, {"MR": -1.0})]}, "MR"),
    ({"max_drift": 0.0}, "max_drift"),
]


def _simulate(model, change):
    params = dict(PAPER_PARAMS)
    kwargs = {"t_end": 100.0}
    for k, v in change.items():
        (params if k in PAPER_PARAMS else kwargs)[k] = v
    return model.simulate(params, **kwargs)


@pytest.mark.parametrize(("change", "name"), PARAM_CASES + STATE_CASES + RUN_CASES)
def test_simulate_names_the_argument_before_integrating(model, calls, change, name):
    with pytest.raises(ValueError, match=re.escape(f"`{name}`")):
        _simulate(model, change)
    assert calls == []


@pytest.mark.parametrize(("change", "name"), PARAM_CASES[:10] + STATE_CASES[:4]
                         + [({"t_end": -1.0}, "t_end"), ({"rtol": 0.0}, "rtol"),
                            ({"rtol": -1.0}, "rtol")])
def test_model_simulate_names_the_argument_before_integrating(model, calls, change, name):
    params = dict(PAPER_PARAMS)
    kwargs = {}
    for k, v in change.items():
        (params if k in PAPER_PARAMS else kwargs)[k] = v
    with pytest.raises(ValueError, match=re.escape(name)):
        model.simulate(params, **{"t_end": 1.0, **kwargs})
    assert calls == []


def test_the_general_model_names_the_argument_before_integrating(model, calls):
    """The same checks through the general API, by the script's names."""
    m = model.model
    for kwargs, name in [({"params": {"MB": -500.0}}, "MB"), ({"params": {"BETA": (1, 1, 5)}},
                         "BETA"), ({"params": {"RHO(1)": math.nan}}, "RHO(1)"),
                         ({"initial": {"U": (0, 0, math.inf, 1, 0, 0, 0)}}, "U"),
                         ({"t_end": 0.0}, "t_end"), ({"method": "EULER"}, "method")]:
        with pytest.raises(ValueError, match=re.escape(f"`{name}`")):
            m.simulate(**kwargs)
    assert calls == []

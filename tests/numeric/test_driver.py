"""The one driver: closed forms, sampling, projection, failures as statuses, arguments."""

import math

import numpy as np
import pytest

from formac.numeric.driver import integrate
from formac.numeric.integrators import METHODS
from formac.numeric.status import NON_FINITE, SOLVER_FAILED

ADAPTIVE = [m for m, v in METHODS.items() if not v.fixed_step]
PLAIN = [m for m, v in METHODS.items() if not v.quaternions]  # every method but LieRK4


def _decay(t, y):
    return -y


def _oscillator(t, y):
    return np.array([y[1], -y[0]])


def _options(method):
    return {"step": 1e-3} if METHODS[method].fixed_step else {"rtol": 1e-10, "atol": 1e-12}


@pytest.mark.parametrize("method", PLAIN)
def test_exponential_decay(method):
    t_eval = np.linspace(0.0, 2.0, 11)
    r = integrate(_decay, (0.0, 2.0), [1.0, -3.0], method, t_eval=t_eval, **_options(method))
    assert r.status == 0 and r.success and r.nfev > 0
    np.testing.assert_array_equal(r.t, t_eval)
    tol = {"Midpoint": 1e-6, "BDF": 1e-7}.get(method, 1e-8)
    np.testing.assert_allclose(r.y, np.outer([1.0, -3.0], np.exp(-t_eval)), rtol=0, atol=tol)
    assert r.t_last == 2.0
    np.testing.assert_allclose(r.y_last, r.y[:, -1], rtol=1e-12)  # the sample: dense output


@pytest.mark.slow
@pytest.mark.parametrize(("method", "tol"), [("DOP853", 1e-8), *((m, 1e-7) for m in (
    "RK45", "LSODA", "Radau", "BDF", "RK4"))])
def test_every_step_is_recorded_without_t_eval(method, tol):
    r = integrate(_oscillator, (0.0, 10.0), [1.0, 0.0], method, **_options(method))
    assert r.t[0] == 0.0 and r.t[-1] == 10.0 and np.all(np.diff(r.t) > 0) and r.t.size > 10
    np.testing.assert_allclose(r.y, np.vstack([np.cos(r.t), -np.sin(r.t)]), atol=tol)


def test_rk4_order_is_four():
    steps = np.array([0.2, 0.1, 0.05, 0.025])
    errors = []
    for h in steps:
        r = integrate(_oscillator, (0.0, 4.0), [1.0, 0.0], "RK4", step=h)
        errors.append(np.abs(r.y[:, -1] - [np.cos(4.0), -np.sin(4.0)]).max())
    assert np.polyfit(np.log(steps), np.log(errors), 1)[0] == pytest.approx(4.0, abs=0.1)


def test_rk4_samples_by_hermite_interpolation():
    t_eval = np.linspace(0.0, 1.0, 7)
    r = integrate(_decay, (0.0, 1.0), [1.0], "RK4", t_eval=t_eval, step=0.01)
    np.testing.assert_allclose(r.y[0], np.exp(-t_eval), rtol=1e-8)


def test_a_blow_up_is_a_status_not_nans():
    r = integrate(lambda t, y: -1000.0 * y, (0.0, 10.0), [1.0], "RK4", step=0.1)
    assert r.status == NON_FINITE and "non-finite" in r.message
    assert np.all(np.isfinite(r.y)) and r.t[-1] < 10.0 and r.y.shape == (1, r.t.size)


def test_a_scipy_failure_is_reported():
    r = integrate(lambda t, y: y**2, (0.0, 2.0), [1.0], "RK45", rtol=1e-8, atol=1e-10)
    assert r.status in (SOLVER_FAILED, NON_FINITE) and r.message and r.t[-1] < 1.0 + 1e-6


def _overflows_after_one(t, y):
    # Python float arithmetic raises where numpy's gives inf: exp(800) > max float
    return np.array([-y[0] + (math.exp(800.0 * float(t)) if t > 1.0 else 0.0)])


@pytest.mark.parametrize("method", ADAPTIVE)
@pytest.mark.parametrize("hooks", [False, True])
def test_an_overflow_in_the_rhs_is_a_status(method, hooks):
    options = {"progress": lambda t: None} if hooks else {}
    r = integrate(_overflows_after_one, (0.0, 3.0), [1.0], method, rtol=1e-8, atol=1e-10,
                  **options)
    assert r.status == NON_FINITE and "overflowed (OverflowError)" in r.message
    t_over = float(r.message.split("t = ")[1].rstrip("."))
    assert 1.0 < t_over < 3.0 and 0.5 < r.t[-1] <= t_over
    np.testing.assert_allclose(r.y[0], np.exp(-r.t), rtol=1e-6)  # the states before it


def test_an_overflow_at_the_initial_state():
    r = integrate(lambda t, y: np.array([math.exp(800.0)]), (0.0, 1.0), [1.0], "RK45")
    assert r.status == NON_FINITE and "overflowed" in r.message and r.t.tolist() == [0.0]


@pytest.mark.parametrize("method", [*ADAPTIVE, "RK4"])
def test_progress_after_every_step(method):
    seen = []
    r = integrate(_oscillator, (0.0, 5.0), [1.0, 0.0], method, progress=seen.append,
                  **({"step": 0.01} if method == "RK4" else {}))
    assert seen[-1] == 5.0 and np.all(np.diff(seen) > 0) and r.t[1:].tolist() == seen


@pytest.mark.parametrize("method", ADAPTIVE)
def test_the_driver_is_solve_ivp_step_for_step(method):
    """The one driver steps SciPy's solvers as solve_ivp does: the same samples,
    with or without progress reports."""
    from scipy.integrate import solve_ivp

    t_eval = np.linspace(0.0, 5.0, 9)
    plain = solve_ivp(_oscillator, (0.0, 5.0), [1.0, 0.0], method=method, rtol=1e-8,
                      atol=1e-10, t_eval=t_eval)
    seen = []
    for progress in (None, seen.append):
        driven = integrate(_oscillator, (0.0, 5.0), [1.0, 0.0], method, rtol=1e-8,
                           atol=1e-10, t_eval=t_eval, progress=progress)
        np.testing.assert_array_equal(driven.t, plain.t)
        np.testing.assert_array_equal(driven.y, plain.y)
    assert seen[-1] == 5.0 and np.all(np.diff(seen) > 0)


def _rotation(t, y):
    """A rotation of R^4: |y| is constant."""
    return np.array([y[1], -y[0], 2 * y[3], -2 * y[2]])


@pytest.mark.slow
@pytest.mark.parametrize("method", [m for m in PLAIN if m != "LSODA"])
def test_projection_keeps_the_norm_and_the_solution(method):
    t_eval = np.linspace(0.0, 30.0, 61)
    y0 = [0.6, 0.0, 0.8, 0.0]
    opts = {"step": 0.002} if METHODS[method].fixed_step else {"rtol": 1e-6, "atol": 1e-9}
    r = integrate(_rotation, (0.0, 30.0), y0, method, t_eval=t_eval,
                  quaternions=[(0, 1, 2, 3)], **opts)
    assert r.status == 0
    np.testing.assert_allclose(np.linalg.norm(r.y, axis=0), 1.0, atol=1e-15)
    exact = np.vstack([0.6 * np.cos(t_eval), -0.6 * np.sin(t_eval), 0.8 * np.cos(2 * t_eval),
                       -0.8 * np.sin(2 * t_eval)])
    np.testing.assert_allclose(r.y, exact, atol=1e-3)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"fun": 3}, "fun"),
    ({"method": "Euler"}, "method"),
    ({"t_span": (1.0, 0.0)}, "t_span"),
    ({"t_span": (0.0,)}, "t_span"),
    ({"t_span": (0.0, np.inf)}, "t_span"),
    ({"y0": [[1.0]]}, "y0"),
    ({"y0": []}, "y0"),
    ({"y0": [np.nan]}, "y0"),
    ({"rtol": 0.0}, "rtol"),
    ({"rtol": -1e-6}, "rtol"),
    ({"atol": -1.0}, "atol"),
    ({"atol": [1e-9, 1e-9]}, "atol"),
    ({"t_eval": [0.5, 0.2]}, "t_eval"),
    ({"t_eval": [0.0, 2.0]}, "t_eval"),
    ({"progress": "x"}, "progress"),
    ({"step": 0.1}, "step"),
    ({"method": "RK4"}, "step"),
    ({"method": "RK4", "step": -0.1}, "step"),
    ({"method": "RK4", "step": np.nan}, "step"),
    ({"method": "LieRK4", "step": 0.1}, "quaternions"),
    ({"quaternions": [(0, 1, 2)]}, "quaternions"),
    ({"quaternions": [(0, 1, 2, 9)], "y0": [1.0, 0, 0, 0]}, "quaternions"),
    ({"project": 1}, "project"),
    ({"check_stability": True}, "check_stability"),
])
def test_bad_arguments_raise_value_error_naming_them(kwargs, name):
    args = {"fun": _decay, "t_span": (0.0, 1.0), "y0": [1.0], "method": "RK45", **kwargs}
    with pytest.raises(ValueError, match=f"`{name}`"):
        integrate(args.pop("fun"), args.pop("t_span"), args.pop("y0"), **args)

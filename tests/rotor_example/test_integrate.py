"""Tests of rotor_example.integrate: closed forms, RK4 order, hooks, validation."""

import math

import numpy as np
import pytest

from rotor_example.integrate import METHODS, IntegrationResult, integrate

ADAPTIVE = [m for m in METHODS if m != "RK4"]


def _decay(t, y):
    return -y


def _oscillator(t, y):
    return np.array([y[1], -y[0]])


def _options(method):
    return {"step": 1e-3} if method == "RK4" else {}


@pytest.mark.parametrize("method", METHODS)
def test_exponential_decay(method):
    t_eval = np.linspace(0.0, 2.0, 11)
    res = integrate(
        _decay, (0.0, 2.0), [1.0, -3.0], method, 1e-10, 1e-12, t_eval=t_eval, **_options(method)
    )
    assert isinstance(res, IntegrationResult)
    assert res.status == 0 and res.success and res.nfev > 0
    np.testing.assert_array_equal(res.t, t_eval)
    assert res.y.shape == (2, 11)
    np.testing.assert_allclose(res.y, np.outer([1.0, -3.0], np.exp(-t_eval)), rtol=0, atol=1e-8)


@pytest.mark.parametrize("method", METHODS)
def test_harmonic_oscillator(method):
    res = integrate(_oscillator, (0.0, 10.0), [1.0, 0.0], method, 1e-10, 1e-12, **_options(method))
    assert res.status == 0
    assert res.t[0] == 0.0 and res.t[-1] == 10.0 and np.all(np.diff(res.t) > 0)
    exact = np.vstack([np.cos(res.t), -np.sin(res.t)])
    np.testing.assert_allclose(res.y, exact, rtol=0, atol=1e-7)


def test_rk4_grid_ends_exactly_at_t1():
    res = integrate(_decay, (0.0, 1.0), [1.0], "RK4", 1e-6, 1e-9, step=0.3)
    np.testing.assert_allclose(res.t, [0.0, 0.3, 0.6, 0.9, 1.0])
    assert res.nfev == 1 + 4 * 4


def test_rk4_convergence_order_is_four():
    steps = np.array([0.2, 0.1, 0.05, 0.025])
    errors = []
    for h in steps:
        res = integrate(_oscillator, (0.0, 4.0), [1.0, 0.0], "RK4", 1e-6, 1e-9, step=h)
        errors.append(np.max(np.abs(res.y[:, -1] - [np.cos(4.0), -np.sin(4.0)])))
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert order == pytest.approx(4.0, abs=0.1)


def test_rk4_hermite_samples():
    t_eval = np.linspace(0.0, 1.0, 7)
    res = integrate(_decay, (0.0, 1.0), [1.0], "RK4", 1e-6, 1e-9, t_eval=t_eval, step=0.01)
    np.testing.assert_allclose(res.y[0], np.exp(-t_eval), rtol=1e-8)


def test_rk4_blow_up_is_a_failure_not_nans():
    res = integrate(lambda t, y: -1000.0 * y, (0.0, 10.0), [1.0], "RK4", 1e-6, 1e-9, step=0.1)
    assert res.status < 0 and not res.success
    assert "non-finite" in res.message
    assert np.all(np.isfinite(res.y)) and np.all(np.isfinite(res.t))
    assert res.t[-1] < 10.0 and res.y.shape == (1, res.t.size)


def test_scipy_failure_is_reported():
    res = integrate(lambda t, y: y**2, (0.0, 2.0), [1.0], "RK45", 1e-8, 1e-10)  # blows up at t=1
    assert res.status < 0 and res.message
    assert res.t[-1] < 1.0 + 1e-6


def _overflows_after_one(t, y):
    # Python float arithmetic raises where numpy's gives inf: exp(800) > max float
    return np.array([-y[0] + (math.exp(800.0 * float(t)) if t > 1.0 else 0.0)])


@pytest.mark.parametrize("method", ADAPTIVE)
@pytest.mark.parametrize("hooks", [False, True])
def test_an_overflow_in_the_rhs_is_a_failure_not_a_traceback(method, hooks):
    options = {"progress": lambda t: None} if hooks else {}
    res = integrate(_overflows_after_one, (0.0, 3.0), [1.0], method, 1e-8, 1e-10, **options)
    assert res.status == -2 and not res.success
    assert "overflowed" in res.message and "OverflowError" in res.message
    t_over = float(res.message.split("t = ")[1].rstrip("."))
    assert 1.0 < t_over < 3.0
    # the states before the overflow are kept: they follow exp(-t)
    assert 0.5 < res.t[-1] <= t_over
    np.testing.assert_allclose(res.y[0], np.exp(-res.t), rtol=1e-6)


def test_an_overflow_at_the_initial_state_is_a_failure():
    def rhs(t, y):
        return np.array([math.exp(800.0)])

    res = integrate(rhs, (0.0, 1.0), [1.0], "RK45", 1e-8, 1e-10)
    assert res.status == -2 and "overflowed" in res.message
    assert res.t.tolist() == [0.0]


@pytest.mark.parametrize("method", ADAPTIVE)
def test_progress_path_equals_solve_ivp_path(method):
    seen = []
    t_eval = np.linspace(0.0, 5.0, 9)
    plain = integrate(_oscillator, (0.0, 5.0), [1.0, 0.0], method, 1e-8, 1e-10, t_eval=t_eval)
    driven = integrate(
        _oscillator,
        (0.0, 5.0),
        [1.0, 0.0],
        method,
        1e-8,
        1e-10,
        t_eval=t_eval,
        progress=seen.append,
    )
    np.testing.assert_array_equal(driven.t, plain.t)
    np.testing.assert_array_equal(driven.y, plain.y)
    assert seen[-1] == 5.0 and np.all(np.diff(seen) > 0)


@pytest.mark.parametrize("method", [m for m in METHODS if m != "LSODA"])
def test_renormalize_keeps_the_invariant(method):
    t_eval = np.linspace(0.0, 30.0, 61)
    res = integrate(
        _oscillator,
        (0.0, 30.0),
        [1.0, 0.0],
        method,
        1e-6,
        1e-9,
        t_eval=t_eval,
        renormalize=lambda y: y / np.linalg.norm(y),
        **_options(method),
    )
    assert res.status == 0
    np.testing.assert_allclose(np.linalg.norm(res.y, axis=0), 1.0, atol=1e-14)
    exact = np.vstack([np.cos(t_eval), -np.sin(t_eval)])
    np.testing.assert_allclose(res.y, exact, atol=1e-3)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"rhs": 3}, "rhs"),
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
        ({"renormalize": 1}, "renormalize"),
        ({"renormalize": lambda y: y, "method": "LSODA"}, "renormalize"),
        ({"progress": "x"}, "progress"),
        ({"step": 0.1}, "step"),
        ({"method": "RK4"}, "step"),
        ({"method": "RK4", "step": -0.1}, "step"),
        ({"method": "RK4", "step": np.nan}, "step"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs, name):
    args = {
        "rhs": _decay,
        "t_span": (0.0, 1.0),
        "y0": [1.0],
        "method": "RK45",
        "rtol": 1e-6,
        "atol": 1e-9,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=f"`{name}`"):
        integrate(**args)

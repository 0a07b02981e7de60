"""The fixed-step integrators on the torque-free rigid body and simple systems.

The rigid body (hand-written model folder, Euler parameters as a quaternion
block) has the Jacobi-elliptic closed form of its body rates
(rotor_example.rigid_body.closed_form, checked there against a tight
integration) and conserves the energy, |H| and H in N:

* DOP853 reproduces the closed form; the quaternion stays at unit norm by projection;
* LieRK4 keeps |eps| = 1 to rounding without projection, is RK4 for the
  body rates, and is of order 4; the implicit midpoint conserves the
  quadratic invariants (energy, |H|) to rounding and is of order 2;
* LSODA is not projected between steps: its output quaternion is normalised.
"""

import math

import numpy as np
import pytest

from formac.numeric.driver import integrate
from formac.numeric.integrators import RK4, Hermite, LieRK4, Midpoint
from rotor_example import rigid_body

INERTIA = (2.0, 1.0, 2.0 / 3.0)
W0 = (math.cos(1.1), 0.0, math.sin(1.1))
W = ["W(1)", "W(2)", "W(3)"]


def _rates(r):
    return np.array([r[w] for w in W])


def test_dop853_follows_the_closed_form(system):
    body = system("rigid_body")
    r = body.simulate(rtol=1e-12, atol=1e-14, output_step=0.5)
    assert r.success, r.message
    exact = rigid_body.closed_form(INERTIA, W0, r.t)
    assert np.abs(r.W - exact).max() <= 1e-8
    assert max(r.drift.values()) <= 1e-9
    assert np.abs(r.NORM - 1).max() <= 5e-16


def test_lie_rk4_keeps_the_quaternion_on_the_sphere_without_projection(system):
    body = system("rigid_body")
    f, y0 = body.rhs(), body.state()
    lie = integrate(f, (0.0, 100.0), y0, "LieRK4", step=0.05, quaternions=body.quaternions,
                    project=False)
    assert lie.success and np.abs(np.linalg.norm(lie.y[:4], axis=0) - 1).max() <= 1e-14
    rk4 = integrate(f, (0.0, 100.0), y0, "RK4", step=0.05, quaternions=body.quaternions,
                    project=False)
    assert np.abs(np.linalg.norm(rk4.y[:4], axis=0) - 1).max() > 1e-10  # RK4 drifts off
    assert np.abs(lie.y[4:] - rk4.y[4:]).max() <= 1e-12  # the body rates: RK4's
    assert lie.nfev == rk4.nfev == 1 + 4 * 2000
    exact = rigid_body.closed_form(INERTIA, W0, lie.t)
    assert np.abs(lie.y[4:] - exact).max() <= 1e-5


@pytest.mark.parametrize(("method", "order"), [("LieRK4", 4), ("Midpoint", 2), ("RK4", 4)])
def test_convergence_order(system, method, order):
    body = system("rigid_body")
    y0 = body.state({"E": [0.1, 0.2, 0.3, math.sqrt(0.86)]})
    ref = body.simulate(initial={"E": [0.1, 0.2, 0.3, math.sqrt(0.86)]}, t_end=10.0,
                        rtol=1e-13, atol=1e-15, output_step=10.0)
    steps = np.array([0.2, 0.1, 0.05, 0.025])
    errors = []
    for h in steps:
        r = integrate(body.rhs(), (0.0, 10.0), y0, method, step=h,
                      quaternions=body.quaternions)
        assert r.success, r.message
        errors.append(np.abs(r.y[:, -1] - ref.y[:, -1]).max())
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(order, abs=0.2)


def test_midpoint_conserves_the_quadratic_invariants(system):
    body = system("rigid_body")
    r = body.simulate(method="Midpoint", step=0.1, output_step=0.5)
    assert r.success, r.message
    assert r.drift["KE"] <= 1e-13 and r.drift["HABS"] <= 1e-13
    assert np.abs(r.NORM - 1).max() <= 1e-14
    assert 1e-6 < r.drift["HN(1)"] < 1e-2  # H in N is not quadratic: second-order error


def test_lsoda_output_is_normalised(system):
    body = system("rigid_body")
    raw = integrate(body.rhs(), (0.0, 100.0), body.state(), "LSODA", rtol=1e-10, atol=1e-12,
                    quaternions=body.quaternions, project=False)
    assert np.abs(np.linalg.norm(raw.y[:4], axis=0) - 1).max() > 1e-13  # not projected
    r = body.simulate(method="LSODA", output_step=0.5)
    assert r.success and np.abs(r.NORM - 1).max() <= 5e-16
    assert np.abs(r.W - rigid_body.closed_form(INERTIA, W0, r.t)).max() <= 1e-6


def _decay(t, y):
    return -y


def test_rk4_grid_ends_exactly_at_t_bound():
    r = integrate(_decay, (0.0, 1.0), [1.0], "RK4", step=0.3)
    assert r.t.tolist() == [0.0, 0.3, 0.6, 0.8999999999999999, 1.0]
    assert r.nfev == 1 + 4 * 4


def test_hermite_is_exact_for_a_cubic():
    # y = t^3 - t on [1, 3]: the cubic Hermite interpolant of its end values and slopes
    d = Hermite(1.0, 3.0, np.array([0.0]), np.array([24.0]), np.array([2.0]), np.array([26.0]))
    t = np.linspace(1.0, 3.0, 9)
    assert np.abs(d(t)[0] - (t**3 - t)).max() <= 1e-12


@pytest.mark.parametrize(("cls", "kwargs", "name"), [
    (RK4, {"step": 0.0}, "step"),
    (RK4, {"step": True}, "step"),
    (RK4, {}, "step"),
    (Midpoint, {"step": 0.1, "check_stability": True}, "check_stability"),
    (LieRK4, {"step": 0.1}, "quaternions"),
    (RK4, {"step": 0.1, "bogus": 1}, "bogus"),
])
def test_solver_options_are_named(cls, kwargs, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        cls(_decay, 0.0, np.array([1.0, 0.0, 0.0, 1.0]), 1.0, **kwargs)

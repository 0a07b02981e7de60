"""The torque-free rigid body: closed form and the structure-preserving methods.

* ``rigid_body.closed_form`` (Jacobi elliptic functions) against a DOP853 run
  at rtol 1e-13, for the GNI body, the Dzhanibekov body and random bodies on
  both sides of the separatrix (M^2 > 2 E I2 and < 2 E I2);
* ``LieRK4`` (formac.numeric.integrators): fourth order (log-log slope 4 +-
  0.2), the Euler parameters at unit norm to rounding without projection,
  and the q, u trajectory of the rotor model identical to classical RK4's
  (the method is RK4 on the vector-space part);
* ``Midpoint`` (implicit midpoint): second order, energy and |H| (quadratic
  invariants) conserved to 1e-13 relative over 100 s, without projection.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formac.numeric.driver import integrate
from rotor_example import rigid_body
from rotor_example.params import PAPER_PARAMS

BLOCK = [(3, 4, 5, 6)]  # the Euler parameters of the body's state (w, eps)


def _tight(inertia, y0, t):
    sol = solve_ivp(rigid_body.rhs(inertia), (0.0, t[-1]), y0, method="DOP853", rtol=1e-13,
                    atol=1e-15, t_eval=t)
    assert sol.success
    return sol.y


def _bodies():
    rng = np.random.default_rng(11)
    cases = [(rigid_body.INERTIA, rigid_body.OMEGA0), ((0.3, 0.35, 0.4), (0.1, 15.0, 0.1))]
    for _ in range(10):
        cases.append((tuple(rng.uniform(1, 3, 3)), tuple(rng.normal(size=3))))
    return cases


@pytest.mark.parametrize(("inertia", "w0"), _bodies())
def test_closed_form_matches_a_tight_integration(inertia, w0):
    t = np.linspace(0.0, 30.0, 301)
    exact = rigid_body.closed_form(inertia, w0, t)
    y = _tight(inertia, rigid_body.initial_state(w0), t)
    near_separatrix = max(w0) == 15.0
    tol = 1e-8 if near_separatrix else 1e-10
    assert np.abs(y[:3] - exact).max() <= tol * np.abs(exact).max()


def test_both_sides_of_the_separatrix_are_covered():
    sides = set()
    for inertia, w0 in _bodies():
        i, w = np.asarray(inertia), np.asarray(w0)
        sides.add(bool(np.sum((i * w) ** 2) > np.sum(i * w * w) * np.sort(i)[1]))
    assert sides == {True, False}


def test_half_period_is_half_the_period_of_the_closed_form():
    inertia, w0 = (0.3, 0.35, 0.4), (0.1, 15.0, 0.1)
    half = rigid_body.half_period(inertia, w0)
    w = rigid_body.closed_form(inertia, w0, np.array([0.0, 2 * half]))
    assert np.abs(w[:, 1] - w[:, 0]).max() <= 1e-9 * 15.0
    assert half == pytest.approx(6.1674729, rel=1e-7)


def _attitude_errors(method, steps, inertia, y0, t_end):
    ref = _tight(inertia, y0, np.array([0.0, t_end]))[:, -1]
    errors = []
    for h in steps:
        r = integrate(rigid_body.rhs(inertia), (0.0, t_end), y0, method, step=h,
                      quaternions=BLOCK, project=False)
        assert r.status == 0
        errors.append(np.abs(r.y[:, -1] - ref).max())
    return np.array(errors), r


@pytest.mark.parametrize(("method", "order"), [("LieRK4", 4), ("Midpoint", 2)])
def test_convergence_order(method, order):
    y0 = rigid_body.initial_state(rigid_body.OMEGA0, (0.1, 0.2, 0.3, np.sqrt(0.86)))
    steps = np.array([0.2, 0.1, 0.05, 0.025])
    errors, _ = _attitude_errors(method, steps, rigid_body.INERTIA, y0, 10.0)
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(order, abs=0.2)


def test_lie_rk4_keeps_the_quaternion_on_the_sphere_without_projection():
    y0 = rigid_body.initial_state(rigid_body.OMEGA0)
    r = integrate(rigid_body.rhs(), (0.0, 100.0), y0, "LieRK4", step=0.05, quaternions=BLOCK,
                  project=False)
    assert np.abs(np.linalg.norm(r.y[3:], axis=0) - 1).max() <= 1e-14
    # classical RK4 without projection drifts off the sphere
    rk = integrate(rigid_body.rhs(), (0.0, 100.0), y0, "RK4", step=0.05)
    assert np.abs(np.linalg.norm(rk.y[3:], axis=0) - 1).max() > 1e-10


def test_midpoint_conserves_energy_and_momentum_exactly():
    inertia = rigid_body.INERTIA
    y0 = rigid_body.initial_state(rigid_body.OMEGA0)
    r = integrate(rigid_body.rhs(inertia), (0.0, 100.0), y0, "Midpoint", step=0.1)
    e = rigid_body.energy(inertia, r.y[:3])
    m = rigid_body.momentum(inertia, r.y[:3])
    assert np.abs(e / e[0] - 1).max() <= 1e-13
    assert np.abs(m / m[0] - 1).max() <= 1e-13
    assert np.abs(np.linalg.norm(r.y[3:], axis=0) - 1).max() <= 1e-14


def test_lie_rk4_on_the_rotor_is_rk4_for_q_and_u(model):
    m = model.model
    f = m.rhs(PAPER_PARAMS)
    y0 = m.state(model.initial(u0=(0.1, 0.2, 0.3, 1.0, 0.0, 0.0, 0.0)))
    lie = integrate(f, (0.0, 5.0), y0, "LieRK4", step=0.05, quaternions=m.quaternions,
                    project=False)
    rk4 = integrate(f, (0.0, 5.0), y0, "RK4", step=0.05, project=False)
    qu = [m.state_labels.index(x) for x in ("Q", *(f"U({k})" for k in range(1, 8)))]
    assert np.abs(lie.y[qu] - rk4.y[qu]).max() <= 1e-12
    assert np.abs(np.linalg.norm(lie.y[list(m.quaternions[0])], axis=0) - 1).max() <= 1e-14
    assert lie.nfev == rk4.nfev == 1 + 4 * 100


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"method": "LieRK4", "step": 0.1}, "quaternions"),
        ({"method": "LieRK4", "quaternions": BLOCK}, "step"),
        ({"method": "LieRK4", "quaternions": BLOCK, "step": -1.0}, "step"),
        ({"method": "LieRK4", "quaternions": [(5, 6, 7, 8)], "step": 0.1}, "quaternions"),
        ({"method": "LieRK4", "quaternions": [(2.5, 3, 4, 5)], "step": 0.1}, "quaternions"),
        ({"method": "LieRK4", "quaternions": BLOCK, "step": 0.1, "project": "yes"}, "project"),
        ({"method": "RK45", "quaternions": [(3, 4, 5)]}, "quaternions"),
        ({"method": "RK45", "check_stability": True}, "check_stability"),
    ],
)
def test_geometric_arguments_are_named(kwargs, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        integrate(rigid_body.rhs(), (0.0, 1.0), rigid_body.initial_state(), **kwargs)
    with pytest.raises(ValueError, match="`step`"):
        integrate(rigid_body.rhs(), (0.0, 1.0), rigid_body.initial_state(), "Midpoint",
                  step=0.0)

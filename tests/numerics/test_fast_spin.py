"""Fast spin: the rotor at 1000 rad/s relative to the body, the body at 100 rad/s.

The paper's body (MB, BETA, hinge at B) with a balanced momentum wheel:
MR = 10 kg, RHO = (50, 30, 30) kg m^2 (axisymmetric), mass centre on the
hinge axis (R = (-0.1, 0, 0)); body rates (0, 60, 80) rad/s, u4 = 1000 rad/s.
(The paper's own rotor, unbalanced and 3.5 m off its axis, takes ~10^6
right-hand-side calls for 10 s at rtol 1e-10: too slow for a test.)  The
wheel's momentum makes the body nutate at 100-210 rad/s (the eigenvalues of
the Jacobian along the motion), which sets the fixed-step methods' stability
limit h < 2 sqrt(2) / max |lambda| ~ 0.0136 s.

Pass bars: an adaptive method conserves K and |H| to 1e-8 relative over
10 s; a fixed step beyond the limit ends with a named status (never an
exception, never NaN or inf in the output); a stable but too long step
that bleeds energy is caught by the drift guard.
"""

import math

import numpy as np
import pytest

from formac.numeric.driver import integrate
from formac.numeric.stability import rk4_growth, stability_limit
from formac.numeric.status import INVARIANT_DRIFT, NON_FINITE, UNSTABLE_STEP
from rotor_example.params import PAPER_PARAMS

pytestmark = pytest.mark.slow  # seconds per test: left out of the fast selection

PARAMS = dict(PAPER_PARAMS, RHO=(50.0, 30.0, 30.0), R=(-0.1, 0.0, 0.0))
U0 = (0.0, 60.0, 80.0, 1000.0, 0.0, 0.0, 0.0)
T_END = 10.0


@pytest.fixture(scope="module")
def adaptive(model):
    run = model.simulate(PARAMS, T_END, u0=U0, method="DOP853", rtol=1e-11, atol=1e-13,
                         t_eval=np.linspace(0.0, T_END, 201))
    assert run.success, run.message
    return run


@pytest.fixture(scope="module")
def step_limit(model, adaptive):
    """2 sqrt(2) / max |eigenvalue| of a central-difference Jacobian along the
    adaptive run (computed here, independently of formac.numeric.stability)."""
    f = model.model.rhs(PARAMS)
    rho = 0.0
    for t, y in zip(adaptive.t[::2], adaptive.y[:, ::2].T, strict=True):
        J = np.empty((15, 15))
        for j in range(15):
            d = 1e-6 * max(1.0, abs(y[j]))
            e = np.zeros(15)
            e[j] = d
            J[:, j] = (f(t, y + e) - f(t, y - e)) / (2 * d)
        rho = max(rho, float(np.abs(np.linalg.eigvals(J)).max()))
    return 2.0 * math.sqrt(2.0) / rho


def test_adaptive_method_conserves_k_and_h(adaptive):
    assert adaptive.u[3].min() > 990.0 and np.linalg.norm(adaptive.u[:3, 0]) == 100.0
    assert np.abs(adaptive.K / adaptive.K[0] - 1).max() <= 1e-8
    assert np.abs(adaptive.H / adaptive.H[0] - 1).max() <= 1e-8


def _y0(model):
    return model.model.state(model.initial(u0=U0))


def test_stability_limit_at_t0_is_the_imaginary_axis_bound(model):
    stab = stability_limit(model.model.rhs(PARAMS), 0.0, _y0(model))
    lam = stab.eigenvalues[np.argmax(np.abs(stab.eigenvalues))]
    assert abs(lam.real) < 1e-2 * abs(lam)  # the nutation: a nearly imaginary pair
    assert stab.limit == pytest.approx(2 * math.sqrt(2) / abs(lam), rel=2e-2)
    assert not stab.stable(1.01 * stab.limit) and stab.stable(0.99 * stab.limit)
    assert rk4_growth(1.01 * stab.limit * lam) > 1 > rk4_growth(0.99 * stab.limit * lam)


@pytest.mark.parametrize("method", ["RK4", "LieRK4"])
@pytest.mark.parametrize("factor", [1.5, 3.0, 10.0])
def test_step_beyond_the_limit_is_a_status(model, step_limit, method, factor):
    run = model.simulate(PARAMS, T_END, u0=U0, method=method, step=factor * step_limit)
    assert run.status == UNSTABLE_STEP
    assert "stability limit" in run.message
    assert run.t.size == 0 or run.t[-1] < 1.0  # stopped at once
    for a in (run.t, run.y, run.K, run.H, run.theta):
        assert np.all(np.isfinite(a))
    if run.K.size:
        assert np.abs(run.K / run.K[0] - 1).max() < 0.5  # what is returned is not garbage


@pytest.mark.parametrize("method", ["RK4", "LieRK4"])
def test_unguarded_blow_up_is_a_status_not_an_exception(model, step_limit, method):
    # without the guard the state overflows inside the generated code (Python
    # floats raise OverflowError there): integrate reports it as status -2
    extra = {"quaternions": model.model.quaternions} if method == "LieRK4" else {}
    r = integrate(model.model.rhs(PARAMS), (0.0, T_END), _y0(model), method,
                  step=10 * step_limit, **extra)
    assert r.status == NON_FINITE and "non-finite" in r.message
    assert np.all(np.isfinite(r.y)) and r.t[-1] < T_END


@pytest.mark.parametrize("method", ["RK4", "LieRK4"])
def test_step_well_within_the_limit_conserves(model, step_limit, method):
    run = model.simulate(PARAMS, T_END, u0=U0, method=method, step=0.05 * step_limit,
                         max_drift=1e-4)
    assert run.success, run.message
    assert np.abs(run.K / run.K[0] - 1).max() <= 1e-4
    assert np.abs(run.H / run.H[0] - 1).max() <= 1e-4


def test_stable_but_dissipative_step_is_caught_by_the_drift_guard(model, step_limit):
    # at half the limit RK4 is stable but damps the nutation by ~5 % per step:
    # K falls by ~2.5 % within a second, which the drift guard reports
    run = model.simulate(PARAMS, T_END, u0=U0, method="RK4", step=0.5 * step_limit,
                         max_drift=1e-3, stability_every=50)
    assert run.status == INVARIANT_DRIFT
    assert "drifted" in run.message and run.t[-1] < T_END

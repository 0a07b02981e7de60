"""Ill-conditioned X: extreme rotor-to-body inertia and mass ratios.

RHO = r (100, 90, 20) kg m^2 (the paper's rotor shape, RHO1 / BETA2 = r) for
r = 1e-8 ... 1e8, and MR = s MB for s = 1e-8 ... 1e4, at a generic state.  The
solve of X udot = Y must succeed with a relative residual <= 1e-10,
measured against the independent Newton-Euler X and Y of
tests/rotor_example/newton_euler.py, and report the condition number: over
this whole range the Newton-Euler cond(X) stays below 1e9 (checked here),
far inside MAX_COND, so SINGULAR would be a wrong answer.  Ratios of 1e-16
for both, beyond the range, and a rotor of zero mass and inertia exercise the
named status SINGULAR.
"""

import math

import numpy as np
import pytest

from formac.numeric.solve import MAX_COND, solve_udot
from formac.numeric.status import SINGULAR, SUCCESS
from rotor_example.params import PAPER_PARAMS
from tests.rotor_example.newton_euler import xy_newton_euler

SHAPE = np.array([100.0, 90.0, 20.0])
Q = 0.7
U = np.array([0.3, -0.2, 0.5, 2.0, 0.1, -0.4, 0.2])
RATIOS = 10.0 ** np.arange(-8, 9, 2)
MASSES = 10.0 ** np.arange(-8, 5, 2)


def params(r, s):
    return dict(PAPER_PARAMS, RHO=tuple(r * SHAPE), MR=s * PAPER_PARAMS["MB"])


def backward_error(X, udot, Y):
    return np.abs(X @ udot - Y).max() / (np.abs(X).sum(axis=1).max() * np.abs(udot).max()
                                         + np.abs(Y).max())


@pytest.mark.parametrize("r", RATIOS)
def test_solve_succeeds_with_small_residual_or_names_the_failure(model, r):
    for s in MASSES:
        p = params(r, s)
        sol = solve_udot(*model.xy(Q, U, p))
        X, Y = xy_newton_euler(Q, U, p)
        assert np.linalg.cond(X) < 1e9 < MAX_COND, (r, s)  # in range: must be solved
        assert sol.status == SUCCESS, (r, s, sol.message)
        assert not np.any(np.isnan(sol.udot))
        assert math.isfinite(sol.cond) and sol.cond == pytest.approx(np.linalg.cond(X),
                                                                     rel=1e-6)
        assert sol.residual <= 1e-10
        assert backward_error(X, sol.udot, Y) <= 1e-10, (r, s)
        # forward error within what the condition number allows
        ref = np.linalg.solve(X, Y)
        assert np.abs(sol.udot - ref).max() <= 1e-13 * sol.cond * np.abs(ref).max()


@pytest.mark.parametrize(("r", "s"), [(RATIOS[0], MASSES[0]), (RATIOS[0], MASSES[-1]),
                                      (RATIOS[-1], MASSES[0]), (RATIOS[-1], MASSES[-1])])
def test_simulation_at_the_corners_reports_the_condition_number(model, r, s):
    p = params(r, s)
    u0 = (0.3, -0.2, 0.5, 2.0, 0.1, -0.4, 0.2)
    run = model.simulate(p, 1.0, q0=Q, u0=u0, rtol=1e-10, atol=1e-12)
    assert run.status == SUCCESS, run.message  # in range (cond < 1e9): it must run
    assert run.cond.size and np.all(np.isfinite(run.cond))
    X, _ = xy_newton_euler(Q, U, p)
    assert run.cond[0] == pytest.approx(np.linalg.cond(X), rel=1e-6)
    # the conservation law holds at the extremes too
    assert np.abs(run.K / run.K[0] - 1).max() <= 1e-8
    assert np.abs(run.H / run.H[0] - 1).max() <= 1e-8


def test_beyond_the_range_the_solve_stops_with_a_named_status(model):
    p = params(1e-16, 1e-16)
    X, Y = model.xy(Q, U, p)
    assert np.linalg.cond(xy_newton_euler(Q, U, p)[0]) > MAX_COND
    sol = solve_udot(X, Y)
    assert sol.status == SINGULAR and "ill-conditioned" in sol.message
    assert sol.cond > MAX_COND and not np.any(np.isnan(sol.udot))
    run = model.simulate(p, 1.0, q0=Q, u0=tuple(U))
    assert run.status == SINGULAR and "ill-conditioned" in run.message
    assert run.t.size == 0


def test_zero_mass_and_inertia_rotor_is_a_clear_error(model):
    p = dict(PAPER_PARAMS, MR=0.0, RHO=(0.0, 0.0, 0.0))
    sol = solve_udot(*model.xy(Q, U, p))
    assert sol.status == SINGULAR and "singular" in sol.message
    assert sol.cond == math.inf and not np.any(np.isnan(sol.udot))
    run = model.simulate(p, 1.0)
    assert run.status == SINGULAR and "singular" in run.message
    assert run.t.size == 0 and not np.any(np.isnan(run.y))
    # the model's own simulate agrees: a status and a message, no NaNs
    res = model.simulate(p, t_end=1.0)
    assert res.status < 0 and "singular" in res.message
    assert not np.any(np.isnan(res.u))

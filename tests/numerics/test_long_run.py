"""Euler-parameter drift over 10^4 s of the paper's case.

How the norm is kept (see formac.numeric.driver): the adaptive methods and
RK4 project the Euler parameters back to unit norm between accepted steps
(the dynamics of q and u do not depend on them, so this changes no q, u
trajectory); LieRK4 moves them by exact rotations and needs no projection.
Pass bars: | |eps| - 1 | <= 1e-9 at every output time, theta in [0, pi] and
no NaN.
"""

import math

import numpy as np
import pytest

from rotor_example.params import PAPER_PARAMS
from tests.rotor_example import kinematics

pytestmark = pytest.mark.slow  # seconds per test: left out of the fast selection

T_END = 1e4
T_EVAL = np.linspace(0.0, T_END, 2001)


def _check(t, quat, theta):
    assert np.all(np.isfinite(quat)) and np.all(np.isfinite(theta))
    assert np.abs(np.linalg.norm(quat, axis=0) - 1).max() <= 1e-9
    assert np.all((theta >= 0) & (theta <= math.pi))
    assert theta.max() - theta.min() > 0.5  # it does move


def test_projection_keeps_the_norm_over_1e4_s(model):
    res = model.simulate(PAPER_PARAMS, t_end=T_END, rtol=1e-6, atol=1e-8, t_eval=T_EVAL)
    assert res.success, res.message
    _check(res.t, res.quat, res.theta)


@pytest.mark.parametrize(("method", "step"), [("LieRK4", 0.5), ("RK4", 0.5)])
def test_fixed_step_methods_keep_the_norm_over_1e4_s(model, method, step):
    run = model.simulate(PAPER_PARAMS, T_END, method=method, step=step, t_eval=T_EVAL)
    assert run.success, run.message
    _check(run.t, run.quat, run.theta)
    # (at h = 0.5 RK4 bleeds ~24 % of K over 10^4 s: the norm is kept anyway)
    if method == "LieRK4":  # exact rotations: only rounding, without any projection
        assert np.abs(np.linalg.norm(run.quat, axis=0) - 1).max() <= 1e-13


def test_theta_is_never_nan_from_arccos_rounding():
    # an Euler-parameter vector a hair longer than 1 makes C11 < -1
    eps = np.array([[0.0, 1.0 + 1e-15, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0 + 1e-15]])
    C = kinematics.direction_cosines(eps)
    assert C[0, 0, 0] < -1 and C[1, 0, 0] <= 1
    theta = kinematics.theta(C)
    assert theta[0] == math.pi and theta[1] == 0.0

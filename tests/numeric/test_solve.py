"""The solve of X*UDOT = Y: Cholesky or LU, the condition guard, locked speeds."""

import math

import numpy as np
import pytest

from formac.numeric.solve import MAX_COND, condition, fast_solver, solve_udot
from formac.numeric.status import SINGULAR, SUCCESS, NonFinite, Singular


def _spd(rng, n, cond=10.0):
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return q @ np.diag(np.geomspace(1.0, cond, n)) @ q.T


@pytest.mark.parametrize("spd", [True, False])
def test_solve_agrees_with_numpy(spd):
    rng = np.random.default_rng(1)
    for n in (1, 3, 7):
        X = -_spd(rng, n) if spd else rng.normal(size=(n, n)) + 3 * np.eye(n)
        Y = rng.normal(size=n)
        s = solve_udot(X, Y, spd)
        assert s.status == SUCCESS and s.residual <= 1e-14
        np.testing.assert_allclose(s.udot, np.linalg.solve(X, Y), rtol=1e-12)
        assert s.cond == pytest.approx(np.linalg.cond(X))
        np.testing.assert_allclose(fast_solver(n, spd)(X, Y, 0.0), s.udot, rtol=1e-12)


def test_not_positive_definite_is_named():
    X = np.diag([-1.0, 2.0])  # -X is indefinite
    s = solve_udot(X, np.ones(2), spd=True)
    assert s.status == SINGULAR and "not positive definite" in s.message
    assert s.cond == math.inf and not np.any(np.isnan(s.udot))
    assert solve_udot(X, np.ones(2), spd=False).success  # as a general matrix it is fine
    with pytest.raises(Singular, match=r"not positive definite at t = 2\.5"):
        fast_solver(2, True)(X, np.ones(2), 2.5)
    assert condition(X, spd=True) == math.inf and condition(X, spd=False) == 2.0


def test_ill_conditioned_and_singular():
    X = -np.diag([1.0, 1e-15])
    s = solve_udot(X, np.ones(2))
    assert s.status == SINGULAR and "ill-conditioned" in s.message and s.cond > MAX_COND
    s = solve_udot(np.array([[1.0, 2.0], [2.0, 4.0]]), np.ones(2), spd=False)
    assert s.status == SINGULAR and "singular" in s.message
    with pytest.raises(Singular, match="LU pivot 2 is zero"):
        fast_solver(2, False)(np.array([[1.0, 2.0], [2.0, 4.0]]), np.ones(2), 0.0)
    s = solve_udot(np.array([[np.nan, 0.0], [0.0, -1.0]]), np.ones(2))
    assert s.status == SINGULAR and "not finite" in s.message
    # a NaN is no singular X: NaN out of Cholesky (the right-hand side reports it), or
    # NonFinite from LU (whose determinant's sign it would garble)
    nan_x = np.array([[np.nan, 0.0], [0.0, -1.0]])
    assert np.isnan(fast_solver(2, True)(nan_x, np.ones(2), 3.0)).any()
    with pytest.raises(NonFinite, match="X or Y became non-finite at t = 3"):
        fast_solver(2, False)(nan_x, np.ones(2), 3.0)


def test_lu_notices_a_change_of_sign_of_the_determinant():
    solve = fast_solver(2, False)
    solve(np.diag([-1.0, -0.5]), np.ones(2), 1.0)
    solve(np.array([[0.0, -1.0], [0.4, 0.0]]), np.ones(2), 1.1)  # a row swap: det still > 0
    with pytest.raises(Singular, match=r"passed through a singular matrix by t = 1\.2"):
        solve(np.diag([-1.0, 0.5]), np.ones(2), 1.2)


def test_locked_speeds_leave_the_solve():
    rng = np.random.default_rng(4)
    X, Y = -_spd(rng, 5), rng.normal(size=5)
    free = [0, 1, 3, 4]
    for spd in (True, False):
        u = fast_solver(5, spd, free)(X, Y, 0.0)
        assert u[2] == 0.0
        np.testing.assert_allclose(u[free], np.linalg.solve(X[np.ix_(free, free)], Y[free]),
                                   rtol=1e-12)

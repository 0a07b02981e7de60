"""The solve of X*UDOT = Y: Cholesky or LU, the condition guard, locked speeds."""

import math

import numpy as np
import pytest

from formac.numeric.solve import (
    MAX_COND,
    batch_solver,
    condition,
    fast_solver,
    ordered_sum,
    solve_udot,
)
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


def _stack(rng, m, n=7, spd=True):
    X = np.empty((n, n, m))
    for j in range(m):
        X[:, :, j] = -_spd(rng, n, cond=100.0) if spd else rng.normal(size=(n, n)) + 3 * np.eye(n)
    return X, rng.normal(size=(n, m))


@pytest.mark.parametrize("spd", [True, False])
def test_a_batch_is_solved_column_by_column(spd):
    rng = np.random.default_rng(4)
    X, Y = _stack(rng, 30, spd=spd)
    r = batch_solver(7, spd)(X, Y, 30)
    assert (r.pivot == 0).all()
    for j in range(30):
        np.testing.assert_allclose(r.udot[:, j], np.linalg.solve(X[:, :, j], Y[:, j]),
                                   rtol=1e-11, atol=1e-13)
        if not spd:
            assert r.sign[j] == np.sign(np.linalg.det(X[:, :, j]))
    # a column's solution does not depend on the other columns of its batch
    sub = batch_solver(7, spd)(X[:, :, [5, 2]], Y[:, [5, 2]], 2)
    assert np.array_equal(sub.udot, r.udot[:, [5, 2]]) and np.array_equal(sub.sign, r.sign[[5, 2]])
    # the same X for every column (entries without the batch axis) is broadcast
    same = batch_solver(7, spd)(X[:, :, 0], Y, 30)
    np.testing.assert_allclose(same.udot, np.linalg.solve(X[:, :, 0], Y), rtol=1e-11, atol=1e-13)


@pytest.mark.parametrize("rows", [1, 2, 7, 8, 9, 17, 40])
@pytest.mark.parametrize("shape", [(), (1,), (1, 1), (3,), (2, 5), (4, 1)])
def test_an_ordered_sum_adds_row_after_row(rows, shape):
    """Also where numpy would sum pairwise (each row a single number)."""
    rng = np.random.default_rng(rows)
    a = rng.normal(size=(rows, *shape)) * 10.0 ** rng.integers(-12, 12, size=(rows, *shape))
    expected = a[0].copy()
    for row in a[1:]:
        expected = expected + row
    assert np.array_equal(ordered_sum(a), expected)


@pytest.mark.parametrize("spd", [True, False])
def test_a_large_batch_system_is_solved_alike_alone_and_in_company(spd):
    """A 12 x 12 X (sums over 8 and more entries): a column alone is solved to
    the bit as in a batch of 9."""
    rng = np.random.default_rng(6)
    X, Y = _stack(rng, 9, n=12, spd=spd)
    r = batch_solver(12, spd)(X, Y, 9)
    assert (r.pivot == 0).all()
    for j in (0, 4, 8):
        alone = batch_solver(12, spd)(X[:, :, [j]], Y[:, [j]], 1)
        assert np.array_equal(alone.udot[:, 0], r.udot[:, j])
        np.testing.assert_allclose(r.udot[:, j], np.linalg.solve(X[:, :, j], Y[:, j]),
                                   rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("spd", [True, False])
def test_a_singular_column_is_flagged_and_the_others_solved(spd):
    rng = np.random.default_rng(5)
    X, Y = _stack(rng, 6, n=3, spd=spd)
    singular = np.array([[1.0, 2, 3], [2, 4, 6], [0, 0, 1]])  # row 2 = 2 row 1
    X[:, :, 2] = np.diag([-1.0, 2.0, -1.0]) if spd else singular
    X[0, 0, 4] = np.nan
    r = batch_solver(3, spd)(X, Y, 6)
    assert r.pivot.tolist() == [0, 0, 2, 0, -1, 0]
    assert (r.udot[:, [2, 4]] == 0).all() and (r.sign[[2, 4]] == 0).all()
    for j in (0, 1, 3, 5):
        alone = batch_solver(3, spd)(X[:, :, [j]], Y[:, [j]], 1)
        assert np.array_equal(alone.udot[:, 0], r.udot[:, j])
    with pytest.raises(Singular, match=r"pivot 2"):
        fast_solver(3, spd)(X[:, :, 2], Y[:, 2], 0.0)  # the one-state solve fails there too


def test_locked_speeds_in_a_batch_are_left_out():
    rng = np.random.default_rng(6)
    X, Y = _stack(rng, 5, n=4)
    free = [0, 2, 3]
    r = batch_solver(4, True, free)(X, Y, 5)
    assert (r.udot[1] == 0).all()
    for j in range(5):
        np.testing.assert_allclose(r.udot[:, j], fast_solver(4, True, free)(X[:, :, j], Y[:, j],
                                                                             0.0), rtol=1e-12)

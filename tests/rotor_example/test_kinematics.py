"""Tests of rotor_example.kinematics (Eqs. 27-43 of the paper)."""

import numpy as np
import pytest

from rotor_example.kinematics import direction_cosines, euler_param_rates, position_rates, theta


def _unit_eps(rng, shape=()):
    eps = rng.normal(size=(*shape, 4))
    return eps / np.linalg.norm(eps, axis=-1, keepdims=True)


def _skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def test_identity_attitude():
    np.testing.assert_array_equal(direction_cosines([0.0, 0.0, 0.0, 1.0]), np.eye(3))
    assert theta(np.eye(3)) == 0.0


def test_rotation_about_b3():
    """eps = (0, 0, sin(phi/2), cos(phi/2)) turns b1 by phi about n3 = b3."""
    phi = 0.7
    c = direction_cosines([0.0, 0.0, np.sin(phi / 2), np.cos(phi / 2)])
    expected = np.array(
        [[np.cos(phi), -np.sin(phi), 0.0], [np.sin(phi), np.cos(phi), 0.0], [0.0, 0.0, 1.0]]
    )
    np.testing.assert_allclose(c, expected, atol=1e-15)
    assert theta(c) == pytest.approx(phi)


def test_direction_cosines_are_orthonormal_and_proper():
    rng = np.random.default_rng(0)
    c = direction_cosines(_unit_eps(rng, (50,)))
    assert c.shape == (50, 3, 3)
    np.testing.assert_allclose(
        c @ np.swapaxes(c, -1, -2), np.broadcast_to(np.eye(3), c.shape), atol=1e-14
    )
    np.testing.assert_allclose(np.linalg.det(c), 1.0, atol=1e-14)


def test_batch_matches_single():
    rng = np.random.default_rng(1)
    eps = _unit_eps(rng, (4, 5))
    u = rng.normal(size=(4, 5, 3))
    c = direction_cosines(eps)
    rates = euler_param_rates(u, eps)
    xdot = position_rates(u, c)
    angles = theta(c)
    assert c.shape == (4, 5, 3, 3) and rates.shape == (4, 5, 4) and xdot.shape == (4, 5, 3)
    assert angles.shape == (4, 5)
    for i in range(4):
        for j in range(5):
            np.testing.assert_array_equal(c[i, j], direction_cosines(eps[i, j]))
            np.testing.assert_array_equal(rates[i, j], euler_param_rates(u[i, j], eps[i, j]))
            np.testing.assert_allclose(xdot[i, j], c[i, j] @ u[i, j], rtol=0, atol=1e-14)
            assert angles[i, j] == theta(c[i, j])


def test_euler_param_rates_preserve_norm_to_first_order():
    rng = np.random.default_rng(2)
    eps = _unit_eps(rng, (100,))
    u = rng.normal(size=(100, 3))
    np.testing.assert_allclose(np.sum(eps * euler_param_rates(u, eps), axis=-1), 0.0, atol=1e-15)


@pytest.mark.parametrize("seed", range(5))
def test_rates_are_consistent_with_direction_cosines(seed):
    """Poisson's equation: dC/dt = C [u x] for the angular velocity u of B in N."""
    rng = np.random.default_rng(10 + seed)
    eps, u = _unit_eps(rng), rng.normal(size=3)
    h = 1e-6
    deps = euler_param_rates(u, eps)
    dc = (direction_cosines(eps + h * deps) - direction_cosines(eps - h * deps)) / (2 * h)
    np.testing.assert_allclose(dc, direction_cosines(eps) @ _skew(u), atol=1e-8)


def test_position_rates():
    c = direction_cosines([0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)])  # 90 deg about b3
    np.testing.assert_allclose(position_rates([1.0, 0.0, 0.0], c), [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(position_rates([0.0, 2.0, 3.0], c), [-2.0, 0.0, 3.0], atol=1e-15)


def test_theta_is_clipped_into_the_arccos_domain():
    c = np.zeros((3, 3, 3))
    c[:, 0, 0] = [1.0 + 1e-15, -1.0 - 1e-15, 0.5]
    angles = theta(c)
    assert not np.any(np.isnan(angles))
    np.testing.assert_allclose(angles, [0.0, np.pi, np.pi / 3])
    assert isinstance(theta(c[0]), float)

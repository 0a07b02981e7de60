"""Tests of the independent kinematics reference (Eqs. 27-43 of the paper), and the
script's kinematical equations against it."""

import numpy as np
import pytest

from tests.rotor_example.kinematics import (
    direction_cosines,
    euler_param_rates,
    position_rates,
    theta,
)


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


# -- the script's kinematical equations and THETA against this reference ---------------------
@pytest.fixture(scope="module")
def rotor():
    from rotor_example import load_model

    return load_model().model


def _state(model, q, u, eps, x):
    values = {"Q": q, "U": list(u), "EPS": list(eps), "XB": list(x)}
    return model.state(values)


def test_the_scripts_rates_are_eqs_27_to_33(rotor):
    rng = np.random.default_rng(21)
    f = rotor.rhs()
    coords = rotor.coordinates
    for _ in range(10):
        eps, u = _unit_eps(rng), rng.normal(size=7)
        y = _state(rotor, rng.uniform(-3, 3), u, eps, rng.normal(size=3))
        rates = f(0.0, y)
        c = direction_cosines(eps)
        assert rates[coords.index("Q")] == u[3]  # Eq. 5
        got = rates[[coords.index(f"EPS({k})") for k in (1, 2, 3, 4)]]
        np.testing.assert_allclose(got, euler_param_rates(u[:3], eps), rtol=0, atol=1e-15)
        got = rates[[coords.index(f"XB({k})") for k in (1, 2, 3)]]
        np.testing.assert_allclose(got, position_rates(u[4:7], c), rtol=0, atol=1e-14)


def test_the_scripts_theta_is_eq_43_written_with_atan2(rotor):
    """THETA = ATAN2(SQRT(C21**2 + C31**2), C11): the arccos of C11 where that is
    accurate (they agree to 1e-12 at random attitudes), exact near 0 where the
    arccos of a rounded C11 is not, and never NaN."""
    rng = np.random.default_rng(22)
    eps = _unit_eps(rng, (200,))
    y = np.array([_state(rotor, 0.0, np.zeros(7), e, np.zeros(3)) for e in eps]).T
    got = rotor.outputs(0.0, y)["THETA"]
    ref = theta(direction_cosines(eps))
    assert np.abs(got - ref).max() <= 1e-12
    # a turn of 1e-8 rad about b3: cos(1e-8) rounds to 1, so the arccos of C11 is 0
    phi = 1e-8
    e = [0.0, 0.0, np.sin(phi / 2), np.cos(phi / 2)]
    small = rotor.outputs(0.0, _state(rotor, 0.0, np.zeros(7), e, np.zeros(3))[:, None])
    assert small["THETA"][0] == pytest.approx(phi, rel=1e-12)
    assert theta(direction_cosines(e)) == 0.0  # (the reference loses the whole angle)
    # Euler parameters a hair longer than 1 make C11 < -1: still pi, not NaN
    e = [0.0, 1.0 + 1e-15, 0.0, 0.0]
    assert direction_cosines(e)[0, 0] < -1
    y = np.zeros(len(rotor.state_labels))
    y[[rotor.state_labels.index(f"EPS({k})") for k in (1, 2, 3, 4)]] = e
    assert rotor.outputs(0.0, y[:, None])["THETA"][0] == np.pi


def test_the_simulated_position_of_b_star_keeps_the_mass_centre_moving_uniformly(rotor):
    """x, the N-coordinates of B* (Eqs. 31-33 integrated), checked against
    momentum conservation, independently of the derived equations: with F = 0
    the system's mass centre moves uniformly, so

        MB x(t) + MR (x(t) + C(t) p(t)) = MR C(0) p(0) + (MB + MR) v_c t

    with p = B - CR(q) R the b-components of the vector from B* to R* (the
    script's P(J), CR the rotation by q about b1), C the direction cosines of
    the simulated Euler parameters (kinematics.direction_cosines), x(0) = 0
    and v_c = MR/(MB + MR) v_R*(0): in the paper's state B is at rest, so
    v_R*(0) = -C(0) CR'(q0) R u4 (the rotor's spin moves its off-axis R*)."""
    from rotor_example.params import PAPER_PARAMS as P

    run = rotor.simulate(t_end=100.0)
    mu = P["MR"] / (P["MR"] + P["MB"])
    B, R = np.array(P["B"]), np.array(P["R"])

    def cr(a):
        return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    def cr_rate(a):  # d CR / d q
        return np.array([[0, 0, 0], [0, -np.sin(a), -np.cos(a)], [0, np.cos(a), -np.sin(a)]])

    C = np.array([direction_cosines(e) for e in run.EPS.T])
    p = np.array([B - cr(a) @ R for a in run.Q])
    rel = np.einsum("kij,kj->ki", C, p)  # B* to R*, in N
    v_c = mu * (C[0] @ (-cr_rate(run.Q[0]) @ R) * run.U[3, 0])
    expected = mu * (rel[0] - rel) + np.outer(run.t, v_c)
    assert np.abs(run.XB).max() > 6.0  # it does move: 6.7 m in 100 s
    assert np.abs(run.XB.T - expected).max() <= 1e-8

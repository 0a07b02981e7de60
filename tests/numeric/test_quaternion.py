"""Quaternion blocks: products, exponentials, normalisation of any layout."""

import math

import numpy as np
import pytest

from formac.numeric.quaternion import Blocks, quat_exp, quat_mul, rate_omega


def test_product_and_exponential():
    i, j, k, one = (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)
    assert quat_mul(i, j) == k and quat_mul(j, i) == (0, 0, -1, 0)
    assert quat_mul(i, i) == (0, 0, 0, -1) and quat_mul(one, k) == k
    e = quat_exp(math.pi / 4, 0.0, 0.0)  # a rotation by pi/2 about the first axis
    np.testing.assert_allclose(e, (math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)))
    np.testing.assert_allclose(quat_exp(1e-6, 0.0, 0.0), (1e-6, 0, 0, 1.0))


def test_rate_omega_inverts_the_kinematics():
    rng = np.random.default_rng(2)
    eps = rng.normal(size=4)
    eps /= np.linalg.norm(eps)
    w = rng.normal(size=3)
    deps = 0.5 * np.array(quat_mul(eps, (*w, 0.0)))  # Eqs. 27-30
    np.testing.assert_allclose(rate_omega(eps, deps), w, rtol=1e-12)


def test_blocks_anywhere_in_the_state():
    b = Blocks([(0, 2, 4, 6), (1, 3, 5, 7)], size=8)
    y = np.arange(1.0, 9.0)
    z = b.normalize(y)
    assert np.linalg.norm(z[[0, 2, 4, 6]]) == pytest.approx(1.0)
    assert b.norm_error(z) <= 2e-16 and b.norm_error(y) > 1
    batch = b.normalize(np.tile(y[:, None], (1, 3)))
    np.testing.assert_allclose(batch[:, 1], z)


@pytest.mark.parametrize(("blocks", "size"), [([(0, 1, 2)], 4), ([(0, 1, 2, 2)], 4),
                                              ([(0, 1, 2, 3), (3, 4, 5, 6)], 8),
                                              ([(0, 1, 2, 4)], 4)])
def test_bad_blocks(blocks, size):
    with pytest.raises(ValueError, match="`quaternions`"):
        Blocks(blocks, size)

"""The RK4 stability limit and the per-step h rho guard, on linear systems."""

import math

import numpy as np
import pytest

from formac.numeric.stability import (
    RK4_BOUNDARY,
    beyond_boundary,
    jacobian,
    rk4_growth,
    stability_limit,
)


def _linear(A):
    A = np.asarray(A, dtype=float)
    return lambda t, y: A @ y


def test_rk4_growth_is_the_stability_polynomial():
    z = np.array([0.0, -1.0, 0.5j, -2.0 + 1.0j])
    R = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
    np.testing.assert_allclose(rk4_growth(z), np.abs(R))
    assert rk4_growth(1j * RK4_BOUNDARY) == pytest.approx(1.0)  # |R| = 1 on the axis there


def test_the_limit_of_an_oscillation_is_2_sqrt_2_over_w():
    w = 10.0
    stab = stability_limit(_linear([[0.0, 1.0], [-w * w, 0.0]]), 0.0, np.array([1.0, 0.0]),
                           step=0.3)
    assert stab.limit == pytest.approx(2 * math.sqrt(2) / w, rel=1e-6)
    assert not stab.stable(0.3) and stab.growth > 1.0 and stab.nfev == 4


def test_the_limit_of_a_decay_is_the_real_axis_bound():
    lam = 50.0
    stab = stability_limit(_linear([[-lam]]), 0.0, np.array([1.0]))
    # R(-x) = 1 again at the real root of x^3 - 4 x^2 + 12 x - 24 (= 24 (R(-x) - 1) / x)
    x = stab.limit * lam
    root = [r.real for r in np.roots([1, -4, 12, -24]) if abs(r.imag) < 1e-12]
    assert x == pytest.approx(root[0], rel=1e-5)


def test_a_growing_mode_sets_no_limit():
    stab = stability_limit(_linear([[1.0]]), 0.0, np.array([1.0]))
    assert stab.limit == math.inf


def test_jacobian_of_a_nonlinear_field():
    J = jacobian(lambda t, y: np.array([y[0] * y[1], math.sin(y[0])]), 0.0, np.array([0.5, 2.0]))
    np.testing.assert_allclose(J, [[2.0, 0.5], [math.cos(0.5), 0.0]], rtol=1e-8)


def test_beyond_boundary_from_the_stages():
    w = 1.0
    f = _linear([[0.0, w], [-w, 0.0]])  # normal: |J v| / |v| = w
    y = np.array([1.0, 0.0])
    for h, beyond in ((2.7, False), (2.9, True)):
        k1 = f(0, y)
        k2 = f(0, y + h / 2 * k1)
        k3 = f(0, y + h / 2 * k2)
        assert beyond_boundary(h, k1, k2, k3) is beyond

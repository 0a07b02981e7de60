"""Intermediate-axis flip (Dzhanibekov effect) through the rotor model.

Body B: BETA = (0.3, 0.35, 0.4) kg m^2 spinning at w0 = (0.1, 15, 0.1) rad/s,
just off the separatrix (M^2 - 2 E I2 is 2e-6 of M^2): w2 flips between
+15 and -15 rad/s every half period 2 K(m) / lam, m = 0.99997.

The rotor is made negligible but keeps X well conditioned:

* MR = 1e-6 kg against MB = 1 kg, RHO = (2e-6, 1e-6, 1e-6) kg m^2 (a thin
  axisymmetric disk; RHO2 = RHO3, so X does not depend on q);
* its mass centre on the hinge axis through B* (B = R = 0), so the system's
  mass distribution is rigid;
* u4(0) = -u1(0): the rotor does not spin in N about its axis.  For an
  axisymmetric rotor on a frictionless hinge that axial spin is conserved,
  so it stays zero, and the system moves exactly as one rigid body with the
  principal moments (BETA1, BETA2 + RHO2, BETA3 + RHO3).

Then cond(X) is about 5e5 (smallest eigenvalue of -X ~ RHO1, largest ~ MB);
a rotor of 1e-12 kg m^2, say, would give 1e11 and lose five more digits in
every solve.  The effective moments differ from BETA by 3e-6, which moves
the half period by only 4e-6 relative (the sensitivity is ~ w1^2 / w2^2), so
the required bar against BETA alone (1e-4) holds with room to spare, and the
exact rigid-body reduction is checked to 1e-8.
"""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.special import ellipk

from formac.numeric.solve import condition

BETA = (0.3, 0.35, 0.4)
W0 = (0.1, 15.0, 0.1)
RHO = (2e-6, 1e-6, 1e-6)
PARAMS = {"MB": 1.0, "MR": 1e-6, "BETA": BETA, "RHO": RHO, "B": (0.0, 0.0, 0.0),
          "R": (0.0, 0.0, 0.0), "F": (0.0, 0.0, 0.0), "T": (0.0, 0.0, 0.0)}
U0 = (W0[0], W0[1], W0[2], -W0[0], 0.0, 0.0, 0.0)


def elliptic_half_period(inertia, w):
    """2 K(m) / lam for I1 < I2 < I3 and M^2 > 2 E I2 (Landau & Lifshitz, sec. 37)."""
    i1, i2, i3 = inertia
    e2 = sum(i * x * x for i, x in zip(inertia, w, strict=True))  # 2 E
    m2 = sum((i * x) ** 2 for i, x in zip(inertia, w, strict=True))  # M^2
    assert i1 < i2 < i3 and m2 > e2 * i2
    lam = math.sqrt((i3 - i2) * (m2 - e2 * i1) / (i1 * i2 * i3))
    m = (i2 - i1) * (e2 * i3 - m2) / ((i3 - i2) * (m2 - e2 * i1))
    return 2.0 * float(ellipk(m)) / lam


@pytest.fixture(scope="module")
def flip_run(model):
    half = elliptic_half_period(BETA, W0)
    t_end = 3.6 * half  # four flips
    t = np.linspace(0.0, t_end, round(t_end / 1e-3) + 1)
    run = model.simulate(PARAMS, t_end, u0=U0, method="DOP853", rtol=1e-12, atol=1e-12,
                         t_eval=t)
    assert run.success, run.message
    return run, half


def _crossings(t, w2):
    """Times where w2 changes sign, refined on a cubic spline of the samples."""
    spline = CubicSpline(t, w2)
    idx = np.nonzero(np.sign(w2[:-1]) != np.sign(w2[1:]))[0]
    roots = spline.roots(extrapolate=False)
    out = []
    for i in idx:
        out.append(roots[(roots >= t[i]) & (roots <= t[i + 1])][0])
    return np.array(out)


def test_the_rotor_is_negligible_and_x_well_conditioned(model):
    cond = condition(model.xy(0.0, U0, PARAMS)[0])
    assert 1e5 < cond < 1e7


def test_flip_half_period_matches_the_elliptic_integral(flip_run):
    run, half = flip_run
    w2 = run.u[1]
    assert w2.max() > 14.9 and w2.min() < -14.9  # it does flip
    spacing = np.diff(_crossings(run.t, w2))
    assert spacing.size >= 3
    # the required bar (1e-4), against BETA alone
    assert np.abs(spacing / half - 1).max() <= 1e-4
    # the exact reduction: a rigid body with BETA + (0, RHO2, RHO3)
    exact = elliptic_half_period((BETA[0], BETA[1] + RHO[1], BETA[2] + RHO[2]), W0)
    assert np.abs(spacing / exact - 1).max() <= 1e-8


def test_energy_and_momentum_conserved_through_the_flips(flip_run):
    run, _ = flip_run
    assert np.abs(run.K / run.K[0] - 1).max() <= 1e-9
    assert np.abs(run.H / run.H[0] - 1).max() <= 1e-9
    # and the rotor's axial spin in N stays zero (u1 + u4 = 0)
    assert np.abs(run.u[0] + run.u[3]).max() <= 1e-9

"""The torque-free rigid body: equations, invariants and the closed form.

A reference problem for the numerics of the rotor spacecraft: the
same attitude kinematics (Euler parameters, the paper's Eqs. 27-30) driven by
Euler's equations of a single free rigid body,

    I1 w1' = (I2 - I3) w2 w3,   I2 w2' = (I3 - I1) w3 w1,   I3 w3' = (I1 - I2) w1 w2,

whose angular velocity ``w`` (body frame) has a closed form in Jacobi
elliptic functions (Landau & Lifshitz, *Mechanics*, section 37).  With the
moments ordered ``I1 < I2 < I3`` and ``M^2 > 2 E I2`` (``M`` the magnitude of
the angular momentum, ``E`` the kinetic energy),

    w1 = A1 cn(u | m),   w2 = A2 sn(u | m),   w3 = s A3 dn(u | m),
    u = u0 + s lam t,    s = sign(w3(0)),    lam > 0,

    A1^2 = (2 E I3 - M^2) / (I1 (I3 - I1)),   A2^2 = (2 E I3 - M^2) / (I2 (I3 - I2)),
    A3^2 = (M^2 - 2 E I1) / (I3 (I3 - I1)),   lam^2 = (I3 - I2)(M^2 - 2 E I1) / (I1 I2 I3),
    m = (I2 - I1)(2 E I3 - M^2) / ((I3 - I2)(M^2 - 2 E I1)).

For ``M^2 < 2 E I2`` the same formulas hold with the suffixes 1 and 3
exchanged (then ``I1 > I2 > I3`` and ``u = u0 - s lam t``).
:func:`closed_form` reduces any body and initial rate to one of these by a
permutation of the axes (an odd permutation reverses the sense of the cross
product, which is undone by reversing the sign of ``w``: Euler's equations
are quadratic in ``w``) and fixes the phase ``u0`` from ``w(0)``
with the incomplete elliptic integral of the first kind.

States of :func:`rhs`: ``y = (w1, w2, w3, e1, e2, e3, e4)``, the body rates
and the Euler parameters of the body in N (``e4`` the scalar part).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from formac.numeric.quaternion import Blocks, quat_mul

__all__ = [
    "INERTIA",
    "OMEGA0",
    "closed_form",
    "energy",
    "half_period",
    "initial_state",
    "momentum",
    "momentum_n",
    "rhs",
    "validate_inertia",
]

#: The GNI test body (Hairer, Lubich & Wanner; JuliaGNI GeometricProblems).
INERTIA = (2.0, 1.0, 2.0 / 3.0)
#: Its initial body rates, ``(cos 1.1, 0, sin 1.1)``.
OMEGA0 = (math.cos(1.1), 0.0, math.sin(1.1))


def validate_inertia(inertia) -> np.ndarray:
    """Return ``inertia`` as three positive finite floats.

    Raises
    ------
    ValueError
        If it is not three positive finite numbers.

    Notes
    -----
    The triangle inequality of physical bodies is not required: Euler's
    equations do not need it, and the GNI test moments ``(2, 1, 2/3)`` break
    it (``2 > 1 + 2/3``), which is also why that problem cannot be posed
    through the rotor model, whose ``validate_params`` insists on it.
    """
    try:
        a = np.asarray(inertia, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`inertia` must be three numbers, got {inertia!r}") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"`inertia` must be three positive finite numbers, got {inertia!r}")
    return a


def _omega(omega0) -> np.ndarray:
    try:
        w = np.asarray(omega0, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`omega0` must be three numbers, got {omega0!r}") from None
    if w.shape != (3,) or not np.all(np.isfinite(w)):
        raise ValueError(f"`omega0` must be three finite numbers, got {omega0!r}")
    return w


def initial_state(omega0=OMEGA0, quat0=(0.0, 0.0, 0.0, 1.0)) -> np.ndarray:
    """The 7-state initial value ``(w, eps)`` of :func:`rhs`."""
    eps = np.asarray(quat0, dtype=float)
    if eps.shape != (4,) or not np.all(np.isfinite(eps)) or abs(np.linalg.norm(eps) - 1) > 1e-12:
        raise ValueError(f"`quat0` must be a unit quaternion, got {quat0!r}")
    return np.concatenate([_omega(omega0), eps])


def rhs(inertia=INERTIA):
    """Return ``f(t, y)`` for Euler's equations and the Euler-parameter rates.

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Principal moments ``I1, I2, I3``.

    Returns
    -------
    callable
        ``f(t, y) -> ndarray, shape (7,)`` with ``y = (w1, w2, w3, e1..e4)``.
    """
    i1, i2, i3 = validate_inertia(inertia).tolist()
    a1, a2, a3 = (i2 - i3) / i1, (i3 - i1) / i2, (i1 - i2) / i3

    def f(t, y):
        w1, w2, w3, e1, e2, e3, e4 = y.tolist()
        return np.array([
            a1 * w2 * w3,
            a2 * w3 * w1,
            a3 * w1 * w2,
            0.5 * (w1 * e4 - w2 * e3 + w3 * e2),
            0.5 * (w1 * e3 + w2 * e4 - w3 * e1),
            0.5 * (-w1 * e2 + w2 * e1 + w3 * e4),
            0.5 * (-w1 * e1 - w2 * e2 - w3 * e3),
        ])

    return f


def energy(inertia, w) -> np.ndarray:
    """Kinetic energy ``1/2 w . I w`` for ``w`` of shape (3,) or (3, m)."""
    inertia = np.asarray(inertia, dtype=float).reshape((3,) + (1,) * (np.ndim(w) - 1))
    return 0.5 * np.sum(inertia * np.asarray(w) ** 2, axis=0)


def momentum(inertia, w) -> np.ndarray:
    """Magnitude of the angular momentum ``|I w|`` for ``w`` of shape (3,) or (3, m)."""
    inertia = np.asarray(inertia, dtype=float).reshape((3,) + (1,) * (np.ndim(w) - 1))
    return np.linalg.norm(inertia * np.asarray(w), axis=0)


def momentum_n(inertia, w, eps) -> np.ndarray:
    """N-frame components of the angular momentum ``I w``, shape (3, m): the
    b-frame vector rotated by ``eps``, ``eps (x) (I w, 0) (x) conj(eps)``.

    Constant for the exact motion, so its drift measures the attitude error
    as well as the rate error.  ``eps`` of shape (4, m) is normalized first.
    """
    w = np.atleast_2d(np.asarray(w, dtype=float).T).T
    eps = np.atleast_2d(np.asarray(eps, dtype=float).T).T
    eps = Blocks([range(4)]).normalize(eps)
    h_b = np.asarray(inertia, dtype=float)[:, None] * w
    conj = (-eps[0], -eps[1], -eps[2], eps[3])
    rotated = quat_mul(quat_mul(tuple(eps), (*h_b, np.zeros_like(h_b[0]))), conj)
    return np.array(rotated[:3])


def _reduce(inertia, omega0):
    """Axis permutation and sign that bring the body to the standard case.

    Returns ``order, sign, I, w`` with ``I = inertia[order]`` monotone
    (increasing if ``M^2 > 2 E I2``, else decreasing) and ``w = sign *
    omega0[order]`` a solution of Euler's equations in that order.
    """
    inertia = validate_inertia(inertia)
    w0 = _omega(omega0)
    if len(set(inertia.tolist())) < 3:
        raise ValueError("`inertia` must have three distinct moments for the elliptic closed form")
    e2 = float(np.sum(inertia * w0**2))
    m2 = float(np.sum((inertia * w0) ** 2))
    if e2 == 0:
        raise ValueError("`omega0` must not be zero")
    order = np.argsort(inertia)
    d = m2 - e2 * inertia[order[1]]
    if d == 0:
        raise ValueError("`omega0` lies on the separatrix (M^2 = 2 E I2): no periodic closed form")
    if d < 0:
        order = order[::-1]
    # parity of the permutation ``order`` (a 3-cycle is even, a swap odd)
    sign = 1.0 if tuple(order) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    return order, sign, inertia[order], sign * w0[order], e2, m2


def _constants(i, e2, m2):
    i1, i2, i3 = i
    c13 = e2 * i3 - m2
    c31 = m2 - e2 * i1
    a1 = math.sqrt(max(c13 / (i1 * (i3 - i1)), 0.0))
    a2 = math.sqrt(max(c13 / (i2 * (i3 - i2)), 0.0))
    a3 = math.sqrt(max(c31 / (i3 * (i3 - i1)), 0.0))
    lam = math.sqrt((i3 - i2) * c31 / (i1 * i2 * i3))
    m = (i2 - i1) * c13 / ((i3 - i2) * c31)
    return a1, a2, a3, lam, m


def closed_form(inertia, omega0, t) -> np.ndarray:
    """Exact body rates of the torque-free body at times ``t``.

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Three distinct principal moments.
    omega0 : array_like, shape (3,)
        Body rates at ``t = 0`` (not on the separatrix ``M^2 = 2 E I2``).
    t : array_like, shape (m,)
        Times.

    Returns
    -------
    ndarray, shape (3, m)
        ``w(t)`` from the Jacobi elliptic functions (``scipy.special.ellipj``).
    """
    order, sign, i, w, e2, m2 = _reduce(inertia, omega0)
    a1, a2, a3, lam, m = _constants(i, e2, m2)
    s = 1.0 if w[2] >= 0 else -1.0
    u0 = special.ellipkinc(math.atan2(w[1] / a2, w[0] / a1), m)
    rate = s * math.copysign(lam, i[2] - i[0])  # from w2' = (I3 - I1) w3 w1 / I2
    sn, cn, dn, _ = special.ellipj(u0 + rate * np.asarray(t, dtype=float), m)
    w_std = np.array([a1 * cn, a2 * sn, s * a3 * dn])
    out = np.empty_like(w_std)
    out[order] = sign * w_std
    return out


def half_period(inertia, omega0) -> float:
    """Time between successive sign changes of the intermediate-axis rate.

    ``2 K(m) / lam``: half the period of ``w``.  Near the separatrix this is
    the time between the flips of the Dzhanibekov effect.
    """
    _, _, i, _, e2, m2 = _reduce(inertia, omega0)
    *_, lam, m = _constants(i, e2, m2)
    return 2.0 * float(special.ellipk(m)) / lam

"""Structure-preserving integrators for the attitude (issue 6).

Two fixed-step methods, both written here and tested in ``tests/numerics``:

``"LieRK4"`` (:func:`lie_rk4`)
    The fourth-order commutator-free Lie-group Runge-Kutta method of
    Celledoni, Marthinsen & Owren (2003), applied on the group
    ``R^(n-4) x S^3``: the Euler parameters ``eps`` (a unit quaternion,
    scalar part last, as in the paper's Eqs. 27-30) are moved only by
    quaternion multiplication with exact exponentials, so ``|eps| = 1`` holds
    to rounding at every step *without any projection*, while every other
    state is advanced by the same stages as the classical RK4 (for a vector
    space the method *is* RK4).  With ``F_i = h f(Y_i)`` the "frozen" vector
    fields and ``exp(F) . y`` the flow of ``F`` for unit time,

        Y1 = y0,                     Y2 = exp(F1 / 2) . y0,
        Y3 = exp(F2 / 2) . y0,       Y4 = exp(F3 - F1 / 2) . Y2,
        y1 = exp((-F1 + 2 F2 + 2 F3 + 3 F4) / 12) . exp((3 F1 + 2 F2 + 2 F3 - F4) / 12) . y0,

    where the right-most exponential acts first and the stages sit at
    ``t0 + (0, 1/2, 1/2, 1) h``.  The frozen field of the quaternion block is
    its body angular velocity, recovered from the right-hand side itself:
    ``eps' = 1/2 eps (x) (w, 0)`` (quaternion product ``(x)``, the paper's
    Eqs. 27-30), so ``(w, 0) = 2 conj(eps) (x) eps' / |eps|^2``; the flow of a
    frozen ``w`` over ``h`` is ``eps (x) exp(h w / 2)``.  Any right-hand side
    whose quaternion block has this form can be integrated, the rotor model's
    (block at index 8) and :mod:`rotor_example.rigid_body`'s (index 3) alike.
    Four right-hand-side calls per step (the last stage of one step is not
    reused, but ``f(t1, y1)`` is the next step's first stage).

``"Midpoint"`` (:func:`midpoint_rigid_body`)
    The implicit midpoint rule on the momentum form ``m' = m x I^-1 m`` of
    the torque-free body, followed by the attitude update
    ``eps1 = eps0 (x) exp(h w_mid / 2)`` with ``w_mid = I^-1 (m0 + m1) / 2``.
    Second order.  The midpoint rule preserves every quadratic invariant, so
    the kinetic energy ``m . I^-1 m / 2`` and ``|m|^2`` are conserved to the
    tolerance of the Newton iteration (about 1e-16 relative), and ``|eps| = 1``
    to rounding.  Each Newton iteration evaluates ``f`` once (counted in
    ``nfev``) and its 3x3 Jacobian.

Both return :class:`rotor_example.integrate.IntegrationResult` and detect a
blow-up as a negative ``status`` (``-2``, non-finite state), never raising
for a failed integration.
"""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np

from rotor_example import integrate as _integ

__all__ = [
    "lie_rk4",
    "midpoint_rigid_body",
    "quat_exp",
    "quat_mul",
]


def quat_mul(a, b):
    """Quaternion product ``a (x) b`` of 4-sequences (vector part first, scalar last)."""
    a1, a2, a3, a4 = a
    b1, b2, b3, b4 = b
    return (
        a4 * b1 + b4 * a1 + a2 * b3 - a3 * b2,
        a4 * b2 + b4 * a2 + a3 * b1 - a1 * b3,
        a4 * b3 + b4 * a3 + a1 * b2 - a2 * b1,
        a4 * b4 - a1 * b1 - a2 * b2 - a3 * b3,
    )


def quat_exp(v1, v2, v3):
    """``exp((v, 0))`` of a pure quaternion: ``(sin|v| v/|v|, cos|v|)``, a unit quaternion."""
    a2 = v1 * v1 + v2 * v2 + v3 * v3
    a = math.sqrt(a2)
    if not math.isfinite(a):
        return (math.nan,) * 4
    s = math.sin(a) / a if a > 1e-4 else 1.0 - a2 / 6.0 + a2 * a2 / 120.0
    return (s * v1, s * v2, s * v3, math.cos(a))


def _omega(eps, deps):
    """The body angular velocity of a stage, from ``eps' = 1/2 eps (x) (w, 0)``:
    ``(w, 0) = 2 conj(eps) (x) eps' / |eps|^2`` (the frozen field of the
    quaternion block)."""
    e1, e2, e3, e4 = eps
    w = quat_mul((-e1, -e2, -e3, e4), deps)
    c = 2.0 / (e1 * e1 + e2 * e2 + e3 * e3 + e4 * e4)
    return [c * w[0], c * w[1], c * w[2]]


def _exp(w, c):
    """``exp(c (w, 0))``: the rotation by the frozen ``w`` over ``2 c`` seconds."""
    return quat_exp(c * w[0], c * w[1], c * w[2])


def lie_rk4(rhs, t_span, y0, step, quaternion, t_eval=None, progress=None,
            check_stability=False):
    """Integrate with the commutator-free Lie-group RK4 (``"LieRK4"``).

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y) -> array_like, shape (n,)``; its components
        ``quaternion:quaternion+4`` must be ``1/2 eps (x) (w, 0)``.
    t_span : 2-sequence of float
        ``(t0, t1)`` with ``t0 < t1``.
    y0 : array_like, shape (n,)
        Initial state; its quaternion block is normalized once.
    step : float
        Step size; the last step is shortened to end exactly at ``t1``.
    quaternion : int
        Index of ``e1`` (the block is ``e1, e2, e3, e4``, scalar last).
    t_eval : array_like, optional
        Output times; values between steps by cubic Hermite interpolation,
        with the quaternion block normalized.
    progress : callable, optional
        ``progress(t)`` after every step.
    check_stability : bool
        Stop with status -4 when the stage estimate of ``h rho`` exceeds
        RK4's stability boundary (as in :func:`rotor_example.integrate.integrate`;
        the frozen fields stand for the stage derivatives).

    Returns
    -------
    IntegrationResult
        ``status`` 0; -2 if the state or its derivative became non-finite;
        -4 if ``check_stability`` stopped it.

    Raises
    ------
    ValueError
        For invalid arguments (named in backticks).
    """
    _check_step(step, "LieRK4")
    t0, t1, y0, _, t_eval = _integ._validate(rhs, t_span, y0, "RK4", 1.0, 0.0, t_eval, None,
                                             progress, step)
    k = _check_quaternion(quaternion, y0)
    y0 = y0.copy()
    y0[k : k + 4] /= np.linalg.norm(y0[k : k + 4])
    grid = _integ.fixed_grid(t0, t1, step)
    f = _integ.GuardedRHS(rhs)

    def normalize(y):
        y = np.array(y, dtype=float)
        y[k : k + 4] /= np.linalg.norm(y[k : k + 4])
        return y

    record = _integ._Recorder(t0, y0, t_eval, normalize)
    y = y0
    q = slice(k, k + 4)
    with np.errstate(over="ignore", invalid="ignore"):
        f_old = f(t0, y)
        for t_old, t_new in pairwise(grid):
            h = t_new - t_old
            # vector part: the stages of classical RK4; quaternion: exact rotations
            e1 = y[q].tolist()
            w1 = _omega(e1, f_old[q].tolist())
            y2 = y + (0.5 * h) * f_old
            e2 = quat_mul(e1, _exp(w1, 0.25 * h))
            y2[q] = e2
            k2 = f(t_old + 0.5 * h, y2)
            w2 = _omega(e2, k2[q].tolist())
            y3 = y + (0.5 * h) * k2
            e3 = quat_mul(e1, _exp(w2, 0.25 * h))
            y3[q] = e3
            k3 = f(t_old + 0.5 * h, y3)
            if check_stability and _integ._beyond_boundary(h, f_old, k2, k3):
                return record.result(_integ.UNSTABLE_STEP, _integ._unstable(h, t_old), f.nfev)
            w3 = _omega(e3, k3[q].tolist())
            y4 = y + h * k3
            e4 = quat_mul(e2, _exp([c - 0.5 * a for a, c in zip(w1, w3, strict=True)], 0.5 * h))
            y4[q] = e4
            k4 = f(t_new, y4)
            w4 = _omega(e4, k4[q].tolist())
            y_new = y + (h / 6.0) * (f_old + 2.0 * (k2 + k3) + k4)
            wa = [(3 * a + 2 * b + 2 * c - d) / 12 for a, b, c, d in zip(w1, w2, w3, w4,
                                                                        strict=True)]
            wb = [(-a + 2 * b + 2 * c + 3 * d) / 12 for a, b, c, d in zip(w1, w2, w3, w4,
                                                                         strict=True)]
            y_new[q] = quat_mul(quat_mul(e1, _exp(wa, 0.5 * h)), _exp(wb, 0.5 * h))
            if not np.all(np.isfinite(y_new)):
                return record.result(_integ.NON_FINITE, _integ._non_finite(t_new), f.nfev)
            f_new = f(t_new, y_new)
            if not np.all(np.isfinite(f_new)):
                return record.result(_integ.NON_FINITE, _integ._non_finite(t_new), f.nfev)
            record.add(t_new, y_new, _integ._hermite(t_old, t_new, y, y_new, f_old, f_new))
            if progress is not None:
                progress(t_new)
            y, f_old = y_new, f_new
    return record.result(_integ.SUCCESS, _integ._DONE, f.nfev)


def _check_step(step, method):
    if isinstance(step, bool) or not (np.isscalar(step) and np.isreal(step)
                                      and np.isfinite(step) and step > 0):
        raise ValueError(f"`step` must be a positive finite number for method {method!r}, "
                         f"got {step!r}")


def _check_quaternion(quaternion, y0):
    if isinstance(quaternion, bool) or not isinstance(quaternion, int | np.integer):
        raise ValueError(f"`quaternion` must be the integer index of e1, got {quaternion!r}")
    k = int(quaternion)
    if not 0 <= k <= y0.size - 4:
        raise ValueError(f"`quaternion` = {k} leaves no room for 4 Euler parameters in a state "
                         f"of size {y0.size}")
    if np.linalg.norm(y0[k : k + 4]) == 0:
        raise ValueError("`y0` has a zero quaternion block")
    return k


def midpoint_rigid_body(inertia, y0, t_span, step, t_eval=None, newton_tol=1e-15,
                        max_newton=20):
    """Implicit midpoint on the momentum form of the torque-free body (``"Midpoint"``).

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Principal moments.
    y0 : array_like, shape (7,)
        ``(w1, w2, w3, e1, e2, e3, e4)``: body rates and Euler parameters.
    t_span : 2-sequence of float
        ``(t0, t1)``.
    step : float
        Step size (the last step is shortened to end at ``t1``).
    t_eval : array_like, optional
        Output times (cubic Hermite between steps, quaternion normalized).
    newton_tol : float
        Relative size of the last Newton correction at which to stop.
    max_newton : int
        Iterations allowed per step; more is a failure (``status`` -1).

    Returns
    -------
    IntegrationResult
        States ``(w, eps)`` as rows; ``nfev`` counts evaluations of
        ``m x I^-1 m`` (one per Newton iteration plus the predictor).
    """
    from rotor_example import rigid_body

    inv = 1.0 / rigid_body.validate_inertia(inertia)
    moments = 1.0 / inv
    _check_step(step, "Midpoint")
    t0, t1, y0, _, t_eval = _integ._validate(lambda t, y: y, t_span, y0, "RK4", 1.0, 0.0,
                                             t_eval, None, None, step)
    if y0.size != 7:
        raise ValueError(f"`y0` must have 7 components (w, eps), got {y0.size}")
    y0 = y0.copy()
    y0[3:] /= np.linalg.norm(y0[3:])
    n_steps = max(1, int(np.ceil((t1 - t0) / step - 1e-9)))
    grid = t0 + step * np.arange(n_steps + 1)
    grid[-1] = t1
    nfev = 0
    eye = np.eye(3)

    def f(m):
        nonlocal nfev
        nfev += 1
        return np.cross(m, inv * m)

    def jac(m):
        w = inv * m
        return -_hat(w) + _hat(m) * inv  # d(m x w)/dm = -[w]x + [m]x diag(inv)

    def rates(y):  # full 7-state derivative, for the Hermite output only
        w = y[:3]
        e1, e2, e3, e4 = y[3:].tolist()
        w1, w2, w3 = w.tolist()
        return np.concatenate([inv * np.cross(moments * w, w), 0.5 * np.array([
            w1 * e4 - w2 * e3 + w3 * e2, w1 * e3 + w2 * e4 - w3 * e1,
            -w1 * e2 + w2 * e1 + w3 * e4, -w1 * e1 - w2 * e2 - w3 * e3])])

    def normalize(y):
        y = np.array(y, dtype=float)
        y[3:] /= np.linalg.norm(y[3:])
        return y

    record = _integ._Recorder(t0, y0, t_eval, normalize)
    y = y0
    m = moments * y0[:3]
    with np.errstate(over="ignore", invalid="ignore"):
        for t_old, t_new in pairwise(grid):
            h = t_new - t_old
            z = m + 0.5 * h * f(m)  # explicit Euler predictor of the midpoint
            for _ in range(max_newton):
                g = z - m - 0.5 * h * f(z)
                dz = np.linalg.solve(eye - 0.5 * h * jac(z), g)
                z = z - dz
                if not np.all(np.isfinite(z)):
                    return record.result(_integ.NON_FINITE, _integ._non_finite(t_new), nfev)
                if np.abs(dz).max() <= newton_tol * np.abs(z).max():
                    break
            else:
                return record.result(_integ.SOLVER_FAILED,
                                     f"Newton's iteration did not converge at t = {t_new:.6g}.",
                                     nfev)
            m_new = 2.0 * z - m
            w_mid = inv * z
            eps = quat_mul(y[3:].tolist(), quat_exp(*(0.5 * h * w_mid).tolist()))
            y_new = np.concatenate([inv * m_new, eps])
            if not np.all(np.isfinite(y_new)):
                return record.result(_integ.NON_FINITE, _integ._non_finite(t_new), nfev)
            dense = (_integ._hermite(t_old, t_new, y, y_new, rates(y), rates(y_new))
                     if record.wants(t_new) else None)
            record.add(t_new, y_new, dense)
            y, m = y_new, m_new
    return record.result(_integ.SUCCESS, _integ._DONE, nfev)


def _hat(v):
    """The cross-product matrix ``[v]x`` (``[v]x a = v x a``)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])

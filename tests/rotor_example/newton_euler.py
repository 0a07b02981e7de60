"""Hand-written numeric reference for the rotor example (no symbolic code).

This module recomputes, with plain numpy vector mechanics, the matrices of
``X @ udot = Y`` (Eq. 26) that Appendix B of Levinson (1977) lists and that the
FORMAC program of Appendix A derives.  It is deliberately independent of the
``formac`` package so that it can serve as an oracle for it.

Every vector is stored as its three measure numbers in the body basis
``b1, b2, b3``; vectors of N (velocities, accelerations, angular velocities)
are expressed in that basis too, so cross and dot products can be taken
component-wise.

Kinematics (Eqs. 1-14)
----------------------
* Eqs. 1-2: ``r2 = cos q b2 + sin q b3``, ``r3 = -sin q b2 + cos q b3``.
* Eq. 3: ``w_B = (u1, u2, u3)``; Eqs. 4-5: ``w_R = w_B + u4 b1``, ``u4 = qdot``.
* Eq. 6: ``alpha_B = (u1', u2', u3')``.
* Eq. 7: ``alpha_R = B d/dt(w_R) + w_B x w_R = (u1' + u4', u2', u3')
  + w_B x (u4 b1)``.
* Eqs. 8-10: ``p_PB = (B1, B2, B3)`` (P from B*), ``s = p_PR = R1 b1 + R2 r2 +
  R3 r3`` (P from R*), ``p = p_R*/B* = p_PB - s``.  As ``r2, r3`` turn with
  ``u4 b1`` relative to B, ``B ds/dt = u4 b1 x s`` and therefore
  ``B dp/dt = -u4 b1 x s`` and ``B d2p/dt2 = -u4' b1 x s - u4**2 b1 x (b1 x s)``.
* Eq. 11: ``v_B* = (u5, u6, u7)``.
* Eq. 12: ``v_R* = v_B* + B dp/dt + w_B x p``.
* Eq. 13: ``a_B* = (u5', u6', u7') + w_B x v_B*``.
* Eq. 14: ``a_R* = B d/dt(v_R*) + w_B x v_R*`` with
  ``B d/dt(v_R*) = (u5', u6', u7') + B d2p/dt2 + alpha_B x p + w_B x B dp/dt``.

Inertia and loads (Eqs. 15-22)
------------------------------
* Eq. 15: ``I_B = diag(BETA)``; Eq. 16: ``I_R = RHO1 b1 b1 + RHO2 r2 r2 +
  RHO3 r3 r3``, i.e. ``C diag(RHO) C^T`` with ``C = [b1 | r2 | r3]`` in b.
* Eqs. 17-18: ``F*_B = -MB a_B*``, ``F*_R = -MR a_R*``.
* Eqs. 19-20: ``T*_B = (I_B w_B) x w_B - I_B alpha_B`` and
  ``T*_R = (I_R w_R) x w_R - I_R alpha_R``.
* Eqs. 21-22: force ``F`` on B through B* and torque ``T`` on B; R is free.

Kane's equations (Eqs. 23-26)
-----------------------------
All velocities are linear and homogeneous in ``u`` at fixed ``q``, so the
partial velocities ``d v / d u_r`` are the velocities evaluated at the unit
vector ``u = e_r``.  With them

* Eq. 23: ``F_r = dv_B*/du_r . F + dw_B/du_r . T``,
* Eq. 24: ``F*_r = dv_B*/du_r . F*_B + dv_R*/du_r . F*_R + dw_B/du_r . T*_B
  + dw_R/du_r . T*_R``,
* Eq. 25: ``E_r = F_r + F*_r = 0``, exactly the ``E(J)`` of Appendix A.

``E`` is affine in ``udot``, so (Eq. 26, Appendix A's convention)
``X[:, k] = E(udot = e_k) - E(udot = 0)`` (the coefficient of ``u_k'``) and
``Y = -E(udot = 0)``.  With this sign convention ``X`` is minus the (symmetric,
positive definite) mass matrix, e.g. ``X[4, 4] = -MB - MR``.

Integrals of the motion
-----------------------
``kinetic_energy`` is ``1/2 (MB |v_B*|^2 + MR |v_R*|^2 + w_B . I_B w_B +
w_R . I_R w_R)``.  ``central_angular_momentum`` is the angular momentum about
the system mass center C*: ``I_B w_B + I_R w_R + sum m (r - r_C*) x
(v - v_C*)`` over B* (``r = 0``) and R* (``r = p``).  Both are conserved when
``F = T = 0`` (the latter in N: its b-components obey ``H' + w_B x H = 0``).
"""

import numpy as np

_E1 = np.array([1.0, 0.0, 0.0])


def _params(params):
    """Return the parameters as floats and 3-arrays.

    Parameters
    ----------
    params : dict
        Keys ``'MB'``, ``'MR'`` (floats) and ``'BETA'``, ``'RHO'``, ``'B'``,
        ``'R'``, ``'F'``, ``'T'`` (three floats each); ``'F'`` and ``'T'``
        default to zero.

    Returns
    -------
    dict
        The same keys with numpy values.
    """
    out = {"MB": float(params["MB"]), "MR": float(params["MR"])}
    for key in ("BETA", "RHO", "B", "R"):
        out[key] = np.asarray(params[key], dtype=float).reshape(3)
    for key in ("F", "T"):
        out[key] = np.asarray(params.get(key, (0.0, 0.0, 0.0)), dtype=float).reshape(3)
    return out


def rotor_axes(q):
    """Return the rotor unit vectors ``b1, r2, r3`` as columns (Eqs. 1-2).

    Parameters
    ----------
    q : float
        Hinge angle.

    Returns
    -------
    ndarray, shape (3, 3)
        ``C[:, 0] = b1``, ``C[:, 1] = r2``, ``C[:, 2] = r3`` in the b basis,
        i.e. ``C[j, k] = b_j . r_k``.
    """
    c, s = np.cos(q), np.sin(q)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _geometry(q, p):
    """Return ``s = p^{P/R*}``, ``p = p^{R*/B*}`` and ``I_R`` (Eqs. 8-10, 16)."""
    axes = rotor_axes(q)
    s = axes @ p["R"]
    pos = p["B"] - s
    inertia_r = axes @ np.diag(p["RHO"]) @ axes.T
    return s, pos, inertia_r


def velocities(q, u, params):
    """Return the angular velocities and the mass-center velocities.

    Parameters
    ----------
    q : float
        Hinge angle.
    u : array_like, shape (7,)
        Generalized speeds.
    params : dict
        System parameters (see :func:`xy_newton_euler`).

    Returns
    -------
    w_b, w_r, v_b, v_r : ndarray, shape (3,)
        ``N w^B``, ``N w^R``, ``N v^B*``, ``N v^R*`` in the b basis
        (Eqs. 3, 4, 11, 12).
    """
    return _velocities(q, u, _params(params))


def _velocities(q, u, p):
    """Return ``w_B, w_R, v_B*, v_R*`` (Eqs. 3, 4, 11, 12) for parsed ``p``."""
    u = np.asarray(u, dtype=float)
    s, pos, _ = _geometry(q, p)
    w_b = u[0:3]
    w_r = w_b + u[3] * _E1
    v_b = u[4:7]
    dpos = -u[3] * np.cross(_E1, s)
    v_r = v_b + dpos + np.cross(w_b, pos)
    return w_b, w_r, v_b, v_r


def _accelerations(q, u, udot, p):
    """Return ``alpha_B, alpha_R, a_B*, a_R*`` (Eqs. 6, 7, 13, 14)."""
    u = np.asarray(u, dtype=float)
    udot = np.asarray(udot, dtype=float)
    s, pos, _ = _geometry(q, p)
    w_b, w_r, v_b, v_r = _velocities(q, u, p)
    alpha_b = udot[0:3]
    alpha_r = udot[0:3] + udot[3] * _E1 + np.cross(w_b, w_r)
    a_b = udot[4:7] + np.cross(w_b, v_b)
    dpos = -u[3] * np.cross(_E1, s)
    ddpos = -udot[3] * np.cross(_E1, s) - u[3] ** 2 * np.cross(_E1, np.cross(_E1, s))
    dv_r = udot[4:7] + ddpos + np.cross(alpha_b, pos) + np.cross(w_b, dpos)
    a_r = dv_r + np.cross(w_b, v_r)
    return alpha_b, alpha_r, a_b, a_r


def _partial_velocities(q, p):
    """Return the partial velocities of ``w_B, w_R, v_B*, v_R*``.

    Returns
    -------
    tuple of ndarray, each shape (7, 3)
        Row ``r`` is the partial velocity with respect to ``u_{r+1}``: the
        velocity evaluated at ``u = e_r`` (velocities are linear in ``u``).
    """
    rows = [_velocities(q, unit, p) for unit in np.eye(7)]
    return tuple(np.array(column) for column in zip(*rows, strict=True))


def partial_velocities(q, params):
    """Return the partial velocities of ``w_B, w_R, v_B*, v_R*`` (public form).

    Parameters
    ----------
    q : float
        Hinge angle.
    params : dict
        System parameters (see :func:`xy_newton_euler`).

    Returns
    -------
    tuple of ndarray, each shape (7, 3)
        Row ``r`` is the partial velocity with respect to ``u_{r+1}``; the
        generalized active force of a couple ``T`` on B is ``pw_b @ T``, of a
        force ``F`` at R* ``pv_r @ F`` (Eq. 23's pattern).
    """
    return _partial_velocities(q, _params(params))


def kane_residual(q, u, udot, params):
    """Evaluate ``E_r = F_r + F*_r`` (Eqs. 17-25) for ``r = 1..7``.

    Parameters
    ----------
    q : float
        Hinge angle.
    u : array_like, shape (7,)
        Generalized speeds.
    udot : array_like, shape (7,)
        Their time derivatives.
    params : dict
        System parameters (see :func:`xy_newton_euler`).

    Returns
    -------
    ndarray, shape (7,)
        Kane's equations are ``E = 0``.
    """
    p = _params(params)
    _, _, inertia_r = _geometry(q, p)
    inertia_b = np.diag(p["BETA"])
    w_b, w_r, _, _ = _velocities(q, u, p)
    alpha_b, alpha_r, a_b, a_r = _accelerations(q, u, udot, p)
    force_b = -p["MB"] * a_b
    force_r = -p["MR"] * a_r
    torque_b = np.cross(inertia_b @ w_b, w_b) - inertia_b @ alpha_b
    torque_r = np.cross(inertia_r @ w_r, w_r) - inertia_r @ alpha_r
    pw_b, pw_r, pv_b, pv_r = _partial_velocities(q, p)
    return pv_b @ (p["F"] + force_b) + pv_r @ force_r + pw_b @ (p["T"] + torque_b) + pw_r @ torque_r


def xy_newton_euler(q, u, params):
    """Compute ``X`` and ``Y`` of ``X @ udot = Y`` (Eq. 26) numerically.

    Parameters
    ----------
    q : float
        Hinge angle.
    u : array_like, shape (7,)
        Generalized speeds ``u1..u7``.
    params : dict
        ``'MB'``, ``'MR'`` (floats) and ``'BETA'``, ``'RHO'``, ``'B'``,
        ``'R'``, ``'F'``, ``'T'`` (three floats each, b-frame measure numbers).

    Returns
    -------
    X : ndarray, shape (7, 7)
        ``X[j, k]`` is the coefficient of ``u_{k+1}'`` in ``E_{j+1}``.
    Y : ndarray, shape (7,)
        ``-E`` evaluated with every ``u'`` set to zero.
    """
    e0 = kane_residual(q, u, np.zeros(7), params)
    x = np.column_stack([kane_residual(q, u, unit, params) - e0 for unit in np.eye(7)])
    return x, -e0


def kinetic_energy(q, u, params):
    """Return the kinetic energy of B and R (translation plus rotation).

    Parameters
    ----------
    q : float
        Hinge angle.
    u : array_like, shape (7,)
        Generalized speeds.
    params : dict
        System parameters (see :func:`xy_newton_euler`).

    Returns
    -------
    float
        ``K`` in N-m for the paper's SI parameters.
    """
    p = _params(params)
    _, _, inertia_r = _geometry(q, p)
    w_b, w_r, v_b, v_r = _velocities(q, u, p)
    return 0.5 * float(
        p["MB"] * v_b @ v_b
        + p["MR"] * v_r @ v_r
        + w_b @ (p["BETA"] * w_b)
        + w_r @ (inertia_r @ w_r)
    )


def central_angular_momentum(q, u, params):
    """Return the angular momentum about the system mass center.

    Parameters
    ----------
    q : float
        Hinge angle.
    u : array_like, shape (7,)
        Generalized speeds.
    params : dict
        System parameters (see :func:`xy_newton_euler`).

    Returns
    -------
    ndarray, shape (3,)
        b-frame measure numbers of ``I_B w_B + I_R w_R + sum m (r - r_C*) x
        (v - v_C*)``; its norm is the paper's ``H``.
    """
    p = _params(params)
    _, pos, inertia_r = _geometry(q, p)
    w_b, w_r, v_b, v_r = _velocities(q, u, p)
    mass = p["MB"] + p["MR"]
    r_cm = p["MR"] * pos / mass
    v_cm = (p["MB"] * v_b + p["MR"] * v_r) / mass
    return (
        p["BETA"] * w_b
        + inertia_r @ w_r
        + p["MB"] * np.cross(-r_cm, v_b - v_cm)
        + p["MR"] * np.cross(pos - r_cm, v_r - v_cm)
    )

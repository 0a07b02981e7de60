"""Hand-written numeric reference for the generator's systems (no symbolic code).

For a gyrostat (:class:`rotor_example.kane.Gyrostat`) and a chain
(:class:`rotor_example.kane.Chain`) at a state, this module computes ``X`` and
``Y`` of ``X @ udot = Y`` by the recursive Newton-Euler method, with plain
numpy vector mechanics.  It reads from the system only what it *is* (joint
kinds and axes, rotor axes and references, which parameters there are); every
number (masses, moments, lengths, points, loads) comes from a parameter table
keyed by the model's labels (``"MB"``, ``"BETA(1)"``, ``"IL(2,3)"``), so a
test may draw them at random.  Nothing here uses formac or the program text.

The method (all vectors as measure numbers in the base's basis; at the
instant of evaluation the base's basis is taken as the inertial one, which
loses nothing because no load depends on the base's orientation):

* forward: the angular velocity and acceleration of every body, and the
  velocity and acceleration of its mass centre, body by body outward.  A
  joint axis ``a`` fixed in the parent adds ``u a`` to the angular velocity
  and ``udot a + u (w_parent x a)`` to the angular acceleration; an axis fixed
  in the child adds ``u a`` and ``udot a + u (w_child x a)``.  A point at ``r``
  from a point O of the same body: ``v = v_O + w x r``, ``a = a_O + alpha x r
  + w x (w x r)``.
* backward: each body's inertia force ``m a*`` and inertia moment about its
  mass centre ``I alpha + w x I w``; the wrench that a joint must transmit is
  the sum over the bodies outboard of it, moments taken about the joint
  point.  The generalized force of a joint speed is that moment along the
  joint's axis; of the base's angular speeds, the whole system's moment about
  B* (minus the applied torque T), along b1, b2, b3; of the base's velocity
  speeds, the whole system's force (minus the applied force F).

That is ``tau(u, udot) = M udot + c - Q``; Kane's ``E = F + F* = -tau``, so
(Appendix A's convention) ``X[:, k] = E(udot = e_k) - E(0)`` and ``Y = -E(0)``.

The speeds are ordered as the generator orders them: a gyrostat's
``U(1..3)`` (B's angular velocity in b), ``U(3+i)`` (rotor i's rate),
``U(N+4..N+6)`` (B*'s velocity in b); a chain's joint rates, after B's three
angular speeds and before its three velocity speeds when the base is a body.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def rotation(axis, angle: float) -> np.ndarray:
    """The matrix of the right-handed rotation by ``angle`` about the unit
    vector ``axis`` (Rodrigues): its columns are the turned basis vectors."""
    a = np.asarray(axis, dtype=float)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def _vec(p: dict, name: str, *pre) -> np.ndarray:
    """``name(pre..., 1..3)`` from the parameter table, as a 3-vector."""
    return np.array([float(p[f"{name}({','.join(map(str, (*pre, k)))})"]) for k in (1, 2, 3)])


@dataclass
class Body:
    """A body at the instant: mass, inertia dyadic about its mass centre,
    angular velocity and acceleration, mass centre position, velocity and
    acceleration, all in the base's basis."""

    mass: float
    inertia: np.ndarray
    w: np.ndarray
    alpha: np.ndarray
    r: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def force(self) -> np.ndarray:
        return self.mass * self.a

    def moment(self, about) -> np.ndarray:
        """The inertia moment about the point ``about``."""
        return (self.inertia @ self.alpha + np.cross(self.w, self.inertia @ self.w)
                + np.cross(self.r - about, self.force()))


def _point(r_o, v_o, a_o, w, alpha, r):
    """Position, velocity and acceleration of the point at ``r`` from O in a body."""
    return (r_o + r, v_o + np.cross(w, r),
            a_o + np.cross(alpha, r) + np.cross(w, np.cross(w, r)))


def _base(p, u, ud, omega, velocity):
    """B: its angular velocity is ``u[omega:omega+3]`` in b, its mass centre's
    velocity ``u[velocity:velocity+3]`` (b turns with w, so the acceleration
    adds w x v)."""
    w, alpha = u[omega:omega + 3], ud[omega:omega + 3]
    v = u[velocity:velocity + 3]
    a = ud[velocity:velocity + 3] + np.cross(w, v)
    return Body(float(p["MB"]), np.diag(_vec(p, "BETA")), w, alpha, np.zeros(3), v, a)


def _loads(p):
    keys = [f"F({k})" for k in (1, 2, 3)] + [f"T({k})" for k in (1, 2, 3)]
    f, t = (np.array([float(p.get(k, 0.0)) for k in keys[s:s + 3]]) for s in (0, 3))
    return f, t


# -- the gyrostat ---------------------------------------------------------------------------
def gyrostat_bodies(system, p: dict, q, u, ud):
    """B and the rotors at the state: ``q`` the rotor angles, ``u`` and ``ud``
    the speeds and their rates (arrays of the model's order)."""
    n = len(system.rotors)
    base = _base(p, u, ud, 0, n + 3)
    bodies, hinges = [base], []
    for i, rotor in enumerate(system.rotors, 1):
        axis = _vec(p, "AX", i) if rotor.parameters else np.array(rotor.axis, dtype=float)
        rate, accel = u[2 + i], ud[2 + i]
        w = base.w + rate * axis
        alpha = base.alpha + accel * axis + rate * np.cross(base.w, axis)
        if len(rotor.inertia) == 3 or rotor.offset is not None:
            ref = (_vec(p, "RF", i) if rotor.parameters
                   else np.array(rotor.reference, dtype=float))
            turn = rotation(axis, q[i - 1])
            frame = np.column_stack([axis, turn @ ref, turn @ np.cross(axis, ref)])
        else:
            frame = None
        rho = [float(p[f"RHO({i},{k})"]) for k in range(1, len(rotor.inertia) + 1)]
        if len(rho) == 3:
            inertia = frame @ np.diag(rho) @ frame.T
        else:
            inertia = rho[0] * np.outer(axis, axis) + rho[1] * (np.eye(3) - np.outer(axis, axis))
        hinge = _point(base.r, base.v, base.a, base.w, base.alpha, _vec(p, "B", i))
        s = np.zeros(3) if rotor.offset is None else -(frame @ _vec(p, "R", i))
        r, v, a = _point(*hinge, w, alpha, s)
        bodies.append(Body(float(p[f"MR({i})"]), inertia, w, alpha, r, v, a))
        hinges.append((hinge[0], axis))
    return bodies, hinges


def _gyrostat_residual(system, p, q, u, ud):
    bodies, hinges = gyrostat_bodies(system, p, q, u, ud)
    f, t = _loads(p)
    tau_w = sum(b.moment(np.zeros(3)) for b in bodies) - t
    tau_v = sum(b.force() for b in bodies) - f
    tau_r = [rotor.moment(point) @ axis for rotor, (point, axis) in zip(bodies[1:], hinges,
                                                                        strict=True)]
    return -np.concatenate([tau_w, tau_r, tau_v])


# -- the chain -----------------------------------------------------------------------------
def chain_bodies(system, p: dict, q, u, ud):
    """The base (None for a fixed one) and the links at the state, and for
    each link its joint point and joint axes (in the base's basis)."""
    body = system.base == "body"
    off = 3 if body else 0
    if body:
        base = _base(p, u, ud, 0, system.joints + 3)
        origin = _point(base.r, base.v, base.a, base.w, base.alpha, _vec(p, "PA"))
        w, alpha, frame = base.w, base.alpha, np.eye(3)
    else:
        base = None
        origin = (np.zeros(3),) * 3
        w, alpha, frame = np.zeros(3), np.zeros(3), np.eye(3)
    links, joints = [], []
    s, joint = off, origin
    for j, link in enumerate(system.links, 1):
        if j > 1:
            joint = _point(*joint, w, alpha, float(p[f"L({j - 1})"]) * frame[:, 2])
        first = frame[:, link.axes[0] - 1]          # fixed in the parent
        frame = frame @ rotation(np.eye(3)[link.axes[0] - 1], q[s - off])
        w_new = w + u[s] * first
        alpha_new = alpha + ud[s] * first + u[s] * np.cross(w, first)
        axes = [first]
        if link.dof == 2:
            frame = frame @ rotation(np.eye(3)[link.axes[1] - 1], q[s + 1 - off])
            second = frame[:, link.axes[1] - 1]     # fixed in the link
            w_new = w_new + u[s + 1] * second
            alpha_new = alpha_new + ud[s + 1] * second + u[s + 1] * np.cross(w_new, second)
            axes.append(second)
        s += link.dof
        w, alpha = w_new, alpha_new
        inertia = frame @ np.diag(_vec(p, "IL", j)) @ frame.T
        r, v, a = _point(*joint, w, alpha, float(p[f"LC({j})"]) * frame[:, 2])
        links.append(Body(float(p[f"M({j})"]), inertia, w, alpha, r, v, a))
        joints.append((joint[0], axes))
    return base, links, joints


def _chain_residual(system, p, q, u, ud):
    base, links, joints = chain_bodies(system, p, q, u, ud)
    tau = []
    for j, (point, axes) in enumerate(joints):
        moment = sum(b.moment(point) for b in links[j:])
        tau += [moment @ axis for axis in axes]
    if base is None:
        return -np.array(tau)
    f, t = _loads(p)
    everything = [base, *links]
    tau_w = sum(b.moment(np.zeros(3)) for b in everything) - t
    tau_v = sum(b.force() for b in everything) - f
    return -np.concatenate([tau_w, tau, tau_v])


# -- X, Y and the invariants -----------------------------------------------------------------
def _residual(system, p, q, u, ud):
    if hasattr(system, "rotors"):
        return _gyrostat_residual(system, p, q, u, ud)
    return _chain_residual(system, p, q, u, ud)


def xy(system, p: dict, q, u):
    """``X`` and ``Y`` of ``X @ udot = Y`` at the angles ``q`` (the rotor or
    joint angles, in order) and the speeds ``u``, for the parameter table
    ``p`` (label -> value)."""
    q, u = np.asarray(q, dtype=float), np.asarray(u, dtype=float)
    zero = np.zeros(len(u))
    e0 = _residual(system, p, q, u, zero)
    x = np.column_stack([_residual(system, p, q, u, unit) - e0 for unit in np.eye(len(u))])
    return x, -e0


def invariants(system, p: dict, q, u):
    """The kinetic energy and the angular momentum in the base's basis: about
    the system's mass centre for a free base, about the fixed point O (where
    link 1 hangs) for a fixed one."""
    q, u = np.asarray(q, dtype=float), np.asarray(u, dtype=float)
    zero = np.zeros(len(u))
    if hasattr(system, "rotors"):
        bodies, _ = gyrostat_bodies(system, p, q, u, zero)
        free = True
    else:
        base, bodies, _ = chain_bodies(system, p, q, u, zero)
        free = base is not None
        bodies = ([base] if free else []) + bodies
    ke = 0.5 * sum(b.mass * b.v @ b.v + b.w @ b.inertia @ b.w for b in bodies)
    mass = sum(b.mass for b in bodies)
    rc = sum(b.mass * b.r for b in bodies) / mass if free else np.zeros(3)
    vc = sum(b.mass * b.v for b in bodies) / mass if free else np.zeros(3)
    h = sum(b.inertia @ b.w + b.mass * np.cross(b.r - rc, b.v - vc) for b in bodies)
    return float(ke), h

"""Nonzero loads: the work-energy and angular-impulse balances.

A force F through B* and a couple T on B (body-fixed components, the paper's
Eqs. 21-22); the rotor is free.  Then

* dK/dt = F . v_B* + T . w_B (the power of the loads), and
* d(H_N)/dt = C (T + (r_B* - r_C*) x F) with r_B* - r_C* = -MR/(MB+MR) p_R*/B*,

where H_N = C H_b is the central angular momentum in N (C the direction
cosines of B in N).  Both are checked pointwise along the equations of
motion (a central difference of K and H_N along f) and integrated: K(t) - K(0)
against the cumulative Simpson integral of the power on a 5 ms grid, and
likewise H_N, to the integration tolerance.  The power and the moment are
computed here from u, q and the parameters, not by the generated code.  The
switched torque is integrated in two segments, split at t = 5 s.
"""

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from rotor_example.params import PAPER_PARAMS
from tests.rotor_example import kinematics

F = (3.0, -2.0, 1.0)
T = (2.0, 1.0, -4.0)
U0 = (0.1, -0.2, 0.3, 1.0, 0.5, 0.0, -0.5)


def power(run, p):
    return run.u[4:7].T @ np.asarray(p["F"]) + run.u[0:3].T @ np.asarray(p["T"])


def moment_n(run, p):
    """C (T + (r_B* - r_C*) x F) at every output time, shape (3, m)."""
    out = []
    B, R = np.asarray(p["B"]), np.asarray(p["R"])
    for q, eps in zip(run.q, run.quat.T, strict=True):
        c, s = math.cos(q), math.sin(q)
        p_rb = B - np.array([R[0], R[1] * c - R[2] * s, R[1] * s + R[2] * c])  # Eqs. 8-10
        arm = -p["MR"] / (p["MB"] + p["MR"]) * p_rb
        C = kinematics.direction_cosines(eps)
        out.append(C @ (np.asarray(p["T"]) + np.cross(arm, np.asarray(p["F"]))))
    return np.array(out).T


def h_n(run):
    C = kinematics.direction_cosines(run.quat.T)
    return np.einsum("mij,jm->im", C, run.Hvec)


def test_pointwise_rates_equal_power_and_moment(model):
    p = dict(PAPER_PARAMS, F=F, T=T)
    m = model.model
    f = m.rhs(p)
    labels = m.state_labels
    iq, iu = labels.index("Q"), [labels.index(f"U({k})") for k in range(1, 8)]
    ie = [labels.index(f"EPS({k})") for k in range(1, 5)]
    rng = np.random.default_rng(7)
    for _ in range(5):
        eps = rng.normal(size=4)
        y = m.state({"Q": rng.uniform(-3, 3), "U": rng.normal(size=7).tolist(),
                     "EPS": (eps / np.linalg.norm(eps)).tolist(),
                     "XB": rng.normal(size=3).tolist()})
        ydot = f(0.0, y)
        d = 1e-6

        def k_and_h(z):
            K, H = model.invariants(z[iq], z[iu], p)
            return float(K), kinematics.direction_cosines(z[ie]) @ np.asarray(H)

        (kp, hp), (km, hm) = k_and_h(y + d * ydot), k_and_h(y - d * ydot)
        u, q = y[iu], y[iq]
        run = type("S", (), {"u": u[:, None], "q": [q], "quat": y[ie, None]})
        P = float(power(run, p)[0])
        M = moment_n(run, p)[:, 0]
        assert (kp - km) / (2 * d) == pytest.approx(P, rel=1e-6, abs=1e-6 * abs(P) + 1e-8)
        assert np.abs((hp - hm) / (2 * d) - M).max() <= 1e-6 * max(1.0, np.abs(M).max())


def _balance(run, p_segments, edges):
    """Max errors of K(t) - K(0) = W(t) and H_N(t) - H_N(0) = J(t), relative to
    the size of K and of the change of H_N."""
    K, HN = run.K, h_n(run)
    W = np.zeros_like(K)
    J = np.zeros_like(HN)
    for (ta, tb), p in zip(edges, p_segments, strict=True):
        i = np.nonzero((run.t >= ta - 1e-12) & (run.t <= tb + 1e-12))[0]
        sub = type("S", (), {"u": run.u[:, i], "q": run.q[i], "quat": run.quat[:, i]})
        W[i] = W[i[0]] + cumulative_simpson(power(sub, p), x=run.t[i], initial=0.0)
        J[:, i] = J[:, [i[0]]] + cumulative_simpson(moment_n(sub, p), x=run.t[i], initial=0.0)
    ek = np.abs(K - K[0] - W).max() / np.abs(K).max()
    eh = np.abs(HN - HN[:, [0]] - J).max() / np.abs(J).max()
    return ek, eh, np.abs(W).max(), np.abs(J).max()


def test_constant_loads_work_and_angular_impulse(model):
    p = dict(PAPER_PARAMS, F=F, T=T)
    t = np.linspace(0.0, 10.0, 2001)
    run = model.simulate(p, 10.0, u0=U0, rtol=1e-12, atol=1e-13, t_eval=t)
    assert run.success, run.message
    ek, eh, w, j = _balance(run, [p], [(0.0, 10.0)])
    assert w > 1.0 and j > 1.0  # the loads do change K and H_N
    assert ek <= 1e-9 and eh <= 1e-9


def test_torque_switched_on_at_5_s(model):
    p0 = dict(PAPER_PARAMS, F=F)  # T = 0 before the switch
    p1 = dict(p0, T=T)
    t = np.linspace(0.0, 10.0, 2001)  # contains t = 5 exactly
    run = model.simulate(p0, 10.0, u0=U0, rtol=1e-12, atol=1e-13, t_eval=t,
                         switches=[(5.0, {"T": T})])
    assert run.success, run.message
    assert run.segments == [(0.0, 5.0), (5.0, 10.0)]
    ek, eh, _, _ = _balance(run, [p0, p1], [(0.0, 5.0), (5.0, 10.0)])
    assert ek <= 1e-9 and eh <= 1e-9
    # a single segment with T on all along gives a different, wrong K(10)
    whole = model.simulate(p1, 10.0, u0=U0, rtol=1e-12, atol=1e-13, t_eval=t)
    assert abs(whole.K[-1] - run.K[-1]) > 1e3 * ek * np.abs(run.K).max()


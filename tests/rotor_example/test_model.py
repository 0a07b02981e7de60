"""The rotor model end to end: derived terms vs Appendix B, the generated
evaluator vs an independent Newton-Euler/Kane computation, and the paper's
simulation check (K = 86.4500 N-m, H = 365.7642 kg-m^2/s, conserved)."""

import math
import re

import numpy as np
import pytest

import formac
from rotor_example import PAPER_PARAMS, load_model, validate_params
from tests.conftest import appendix_b_statements
from tests.rotor_example.newton_euler import (
    central_angular_momentum,
    kinetic_energy,
    velocities,
    xy_newton_euler,
)


@pytest.fixture(scope="module")
def model():
    return load_model()


def random_params(rng, loads=True):
    p = {"MB": rng.uniform(100, 1000), "MR": rng.uniform(1, 50)}
    for name in ("BETA", "RHO"):
        a = rng.uniform(10, 100, 3)
        while a.max() > a.sum() - a.max():  # a rigid body's moments: triangle inequality
            a = rng.uniform(10, 100, 3)
        p[name] = tuple(a)
    for name in ("B", "R"):
        p[name] = tuple(rng.uniform(-5, 5, 3))
    for name in ("F", "T"):
        p[name] = tuple(rng.uniform(-10, 10, 3)) if loads else (0.0, 0.0, 0.0)
    return p


def test_derived_terms_are_appendix_b(model):
    outs = model.outputs()
    statements = appendix_b_statements()
    assert len(statements) == 50
    for lhs, rhs in statements:
        assert outs[lhs] is formac.parse(rhs), lhs
    for j in range(1, 8):
        for k in range(1, 8):
            assert outs[f"X({j},{k})"] is outs[f"X({k},{j})"]


def test_xy_agrees_with_newton_euler(model):
    rng = np.random.default_rng(12)
    for _ in range(25):
        p = random_params(rng)
        q = rng.uniform(-math.pi, math.pi)
        u = rng.normal(size=7) * 2
        X, Y = model.xy(q, u, p)
        Xr, Yr = xy_newton_euler(q, u, p)
        assert np.abs(X - Xr).max() <= 1e-10 * np.abs(Xr).max()
        assert np.abs(Y - Yr).max() <= 1e-10 * max(1.0, np.abs(Yr).max())
        assert np.array_equal(X, X.T)


def test_invariants_agree_with_newton_euler(model):
    rng = np.random.default_rng(5)
    for _ in range(10):
        p = random_params(rng)
        q, u = rng.uniform(-3, 3), rng.normal(size=7)
        K, H = model.invariants(q, u, p)
        assert K == pytest.approx(kinetic_energy(q, u, p), rel=1e-12)
        assert H == pytest.approx(central_angular_momentum(q, u, p), rel=1e-10, abs=1e-10)


@pytest.fixture(scope="module")
def paper_run(model):
    return model.simulate(PAPER_PARAMS, t_end=100.0, rtol=1e-10, atol=1e-12,
                          t_eval=np.linspace(0, 100, 1001))


def test_paper_k_and_h(paper_run):
    r = paper_run
    assert r.success, r.message
    assert f"{r.K[0]:.4f}" == "86.4500"
    assert f"{r.H[0]:.4f}" == "365.7642"


def test_conservation_over_100_s(paper_run):
    r = paper_run
    assert np.abs(r.K / r.K[0] - 1).max() <= 1e-9
    assert np.abs(r.H / r.H[0] - 1).max() <= 1e-9
    assert np.abs(np.linalg.norm(r.quat, axis=0) - 1).max() <= 1e-9
    assert np.all((r.theta >= 0) & (r.theta <= math.pi))


def _central_diff(t, y):
    return (y[..., 2:] - y[..., :-2]) / (t[2:] - t[:-2])


def test_loads_change_k_and_h_as_work_and_moment(model):
    # Constant body-fixed F (through B*) and T: dK/dt = F.v_B* + T.w_B, and in N,
    # dH/dt = T + (r_B* - r_cm) x F with r_B* - r_cm = -MR/(MB+MR) p(R*/B*).
    p = dict(PAPER_PARAMS, F=(3.0, -2.0, 1.0), T=(2.0, 1.0, -4.0))
    t = np.linspace(0, 10, 2001)
    r = model.simulate(p, t_end=10.0, rtol=1e-12, atol=1e-13, t_eval=t)
    assert r.success
    F, T = np.array(p["F"]), np.array(p["T"])
    power, moment_n, h_n = [], [], []
    from tests.rotor_example.kinematics import direction_cosines

    for i in range(len(t)):
        q, u = r.q[i], r.u[:, i]
        w_b, _, v_b, _ = velocities(q, u, p)
        power.append(F @ v_b + T @ w_b)
        C = direction_cosines(r.quat[:, i])
        # p(R*/B*) in b: B - (R1 b1 + R2 r2 + R3 r3)
        cq, sq = math.cos(q), math.sin(q)
        R = np.array(p["R"])
        s = np.array([R[0], R[1] * cq - R[2] * sq, R[1] * sq + R[2] * cq])
        pr = np.array(p["B"]) - s
        arm = -p["MR"] / (p["MB"] + p["MR"]) * pr
        moment_n.append(C @ (T + np.cross(arm, F)))
        h_n.append(C @ r.Hvec[:, i])
    dK = _central_diff(t, r.K)
    dH = _central_diff(t, np.array(h_n).T)
    power, moment_n = np.array(power)[1:-1], np.array(moment_n).T[:, 1:-1]
    assert np.abs(dK - power).max() <= 1e-4 * np.abs(power).max()
    assert np.abs(dH - moment_n).max() <= 1e-4 * np.abs(moment_n).max()


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"MB": None}, "MB"),
        ({"BETA": (1.0, 2.0)}, "BETA"),
        ({"MB": -1.0}, "MB"),
        ({"MR": float("nan")}, "MR"),
        ({"R": (0.0, float("inf"), 0.0)}, "R"),
        ({"BETA": (1.0, 1.0, 5.0)}, "BETA"),
        ({"RHO": (-1.0, 1.0, 1.0)}, "RHO"),
        ({"BOGUS": 1.0}, "BOGUS"),
    ],
)
def test_bad_params_name_the_parameter(change, name):
    p = dict(PAPER_PARAMS)
    for k, v in change.items():
        if v is None:
            del p[k]
        else:
            p[k] = v
    with pytest.raises(ValueError, match=re.escape(name)):
        validate_params(p)


def test_bad_simulation_arguments(model):
    with pytest.raises(ValueError, match="t_end"):
        model.simulate(PAPER_PARAMS, t_end=-1.0)
    with pytest.raises(ValueError, match="rtol"):
        model.simulate(PAPER_PARAMS, t_end=1.0, rtol=0.0)
    with pytest.raises(ValueError, match="u0"):
        model.simulate(PAPER_PARAMS, t_end=1.0, u0=(0, 0, float("nan"), 1, 0, 0, 0))
    with pytest.raises(ValueError, match="method"):
        model.simulate(PAPER_PARAMS, t_end=1.0, method="EULER")


def test_massless_rotor_is_a_clear_error(model):
    p = dict(PAPER_PARAMS, MR=0.0, RHO=(0.0, 0.0, 0.0))
    r = model.simulate(p, t_end=1.0)
    assert r.status < 0 and "singular" in r.message

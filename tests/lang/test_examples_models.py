"""The example models: their derived X, Y and energy against equations worked
by hand (the double pendulum) or computed independently with numpy from the
Lagrangian (the chain), through the generated model.py (exec'd here, as the
numeric layer does), and energy conservation over 10 s with scipy.

The double pendulum (examples/double_pendulum.formac), worked by hand.
Two point masses m1, m2 on massless rods L1, L2, angles th1, th2 from the
downward vertical, speeds w1, w2, gravity g along -y:

    r1 = L1 (sin th1, -cos th1)           r2 = r1 + L2 (sin th2, -cos th2)
    v1 = L1 w1 (cos th1, sin th1)         v2 = v1 + L2 w2 (cos th2, sin th2)
    a1 = L1 w1' (cos th1, sin th1) + L1 w1**2 (-sin th1, cos th1)
    a2 = a1 + L2 w2' (cos th2, sin th2) + L2 w2**2 (-sin th2, cos th2)

Partial velocities: dv1/dw1 = dv2/dw1 = L1 (cos th1, sin th1), dv1/dw2 = 0,
dv2/dw2 = L2 (cos th2, sin th2).  With c = cos(th1 - th2), s = sin(th1 - th2)
((cos th2, sin th2).(cos th1, sin th1) = c, (-sin th2, cos th2).(cos th1,
sin th1) = s, (-sin th1, cos th1).(cos th2, sin th2) = -s), Kane's
F_r + F*_r = sum_i (m_i g (0, -1) - m_i a_i) . dv_i/dw_r = 0 gives

    r = 1: -(m1+m2) g L1 sin th1 - (m1+m2) L1**2 w1' - m2 L1 L2 c w2' - m2 L1 L2 s w2**2 = 0
    r = 2: -m2 g L2 sin th2 - m2 L1 L2 c w1' - m2 L2**2 w2' + m2 L1 L2 s w1**2 = 0

so X*UDOT = Y (X the coefficients of w', Y minus the rest) is

    X = -[[(m1+m2) L1**2, m2 L1 L2 c], [m2 L1 L2 c, m2 L2**2]]
    Y = [(m1+m2) g L1 sin th1 + m2 L1 L2 s w2**2,  m2 g L2 sin th2 - m2 L1 L2 s w1**2]

and the energy E = m1 |v1|**2/2 + m2 |v2|**2/2 + m1 g y1 + m2 g y2 is

    E = (m1+m2) L1**2 w1**2/2 + m2 L2**2 w2**2/2 + m2 L1 L2 c w1 w2
        - (m1+m2) g L1 cos th1 - m2 g L2 cos th2.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from formac.derivation import derive_model

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"


def derive(name: str, tmp_path: Path, **options) -> Path:
    path = EXAMPLES / name
    return derive_model(path.read_text(), path.name, folder=tmp_path / name, **options)


def load(folder: Path):
    """model.json, and the functions of model.py (its source exec'd)."""
    meta = json.loads((folder / "model.json").read_text())
    namespace: dict = {}
    exec(compile((folder / "model.py").read_text(), str(folder / "model.py"), "exec"), namespace)
    return meta, namespace["rhs"], namespace["outputs"]


def pendulum_by_hand(th1, th2, w1, w2, m1, m2, l1, l2, g):
    """X, Y and E of the double pendulum, as worked by hand above."""
    c, s = np.cos(th1 - th2), np.sin(th1 - th2)
    x = -np.array([[(m1 + m2) * l1**2, m2 * l1 * l2 * c], [m2 * l1 * l2 * c, m2 * l2**2]])
    y = np.array([(m1 + m2) * g * l1 * np.sin(th1) + m2 * l1 * l2 * s * w2**2,
                  m2 * g * l2 * np.sin(th2) - m2 * l1 * l2 * s * w1**2])
    e = ((m1 + m2) * l1**2 * w1**2 / 2 + m2 * l2**2 * w2**2 / 2 + m2 * l1 * l2 * c * w1 * w2
         - (m1 + m2) * g * l1 * np.cos(th1) - m2 * g * l2 * np.cos(th2))
    return x, y, e


@pytest.fixture(scope="module")
def pendulum_folder(tmp_path_factory):
    return derive("double_pendulum.formac", tmp_path_factory.mktemp("dp"))


@pytest.fixture(scope="module")
def pendulum(pendulum_folder):
    return load(pendulum_folder)


def test_the_double_pendulum_declares_its_model(pendulum):
    meta, _, _ = pendulum
    assert meta["coordinates"] == ["TH(1)", "TH(2)"] and meta["speeds"] == ["W(1)", "W(2)"]
    assert meta["parameters"] == [["M(1)", 1.0], ["M(2)", 1.0], ["L(1)", 1.0], ["L(2)", 1.0],
                                  ["G", 9.81]]
    assert meta["outputs"] == ["E"] and meta["conserved"] == ["E"] and meta["spd"] is True
    assert meta["initial"] == {"TH(1)": 1.0, "TH(2)": 0.5}
    assert meta["time"] == "T" and meta["t_end"] == 10.0 and meta["name"] == "double_pendulum"


def test_the_double_pendulum_matches_the_equations_worked_by_hand(pendulum):
    _, rhs, outputs = pendulum
    rng = np.random.default_rng(1977)
    for _ in range(20):
        th1, th2 = rng.uniform(-np.pi, np.pi, 2)
        w1, w2 = rng.uniform(-3, 3, 2)
        m1, m2, l1, l2 = rng.uniform(0.5, 2.0, 4)
        g = rng.uniform(5, 15)
        y, p = [th1, th2, w1, w2], [m1, m2, l1, l2, g]
        x_got, y_got, rates, integrands = rhs(0.0, y, p)
        x_want, y_want, e_want = pendulum_by_hand(th1, th2, w1, w2, m1, m2, l1, l2, g)
        np.testing.assert_allclose(x_got, x_want, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(y_got, y_want, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(rates, [w1, w2], rtol=0, atol=0)
        assert integrands == []  # (one state: a list)
        (e_got,) = outputs(0.0, y, p)
        assert e_got == pytest.approx(e_want, rel=1e-13, abs=1e-12)


def test_a_batch_gives_what_each_state_gives(pendulum):
    meta, rhs, outputs = pendulum
    rng = np.random.default_rng(5)
    ys = rng.uniform(-2, 2, (4, 6))
    p = [v for _, v in meta["parameters"]]
    xb, yb, rb, ib = rhs(0.0, ys, p)
    (eb,) = outputs(0.0, ys, p)
    assert xb.shape == (2, 2, 6) and yb.shape == (2, 6) and rb.shape == (2, 6)
    assert ib.shape == (0, 6) and eb.shape == (6,)
    for j in range(6):
        x1, y1, r1, _ = rhs(0.0, list(ys[:, j]), p)
        np.testing.assert_allclose(xb[..., j], x1, rtol=1e-15)
        np.testing.assert_allclose(yb[..., j], y1, rtol=1e-15)
        np.testing.assert_allclose(rb[..., j], r1, rtol=1e-15)
        assert eb[j] == pytest.approx(outputs(0.0, list(ys[:, j]), p)[0], rel=1e-15)


def _integrate(rhs, outputs, meta, t_end=10.0):
    """Integrate X*UDOT = Y with scipy (DOP853, rtol 1e-10); E at t = 0..t_end."""
    from scipy.integrate import solve_ivp

    p = [v for _, v in meta["parameters"]]
    labels = meta["coordinates"] + meta["speeds"]
    y0 = [meta["initial"].get(k, 0.0) for k in labels]
    nq = len(meta["coordinates"])

    def f(t, y):
        x, yy, rates, _ = rhs(t, list(y), p)
        return np.concatenate([rates, np.linalg.solve(x, yy)])

    sol = solve_ivp(f, (0.0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=np.linspace(0, t_end, 11))
    assert sol.success, sol.message
    assert nq == len(meta["speeds"])
    return np.array([outputs(t, list(y), p)[0] for t, y in zip(sol.t, sol.y.T, strict=True)])


def test_the_double_pendulum_swings_at_its_normal_mode_frequencies(pendulum_folder):
    """Linearised with equal masses m and lengths l: mass matrix m l^2 [[2, 1],
    [1, 1]], stiffness m g l [[2, 0], [0, 1]], so omega^2 = (2 -+ sqrt 2) g / l
    with th2 = +-sqrt 2 th1.  Started in a mode at th1 = a, the simulated th1
    is a cos(omega t) but for the nonlinearity, which grows as a^2: doubling
    a quadruples the difference (a wrong frequency would double it)."""
    from formac.numeric.model import Model

    model = Model.load(pendulum_folder)
    g = 9.81
    for sign in (-1, 1):
        omega = np.sqrt((2 + sign * np.sqrt(2)) * g)
        off = []
        for a in (1e-3, 2e-3):
            r = model.simulate(initial={"TH(1)": a, "TH(2)": -sign * np.sqrt(2) * a},
                               output_step=0.05)
            assert r.success and r.t[-1] == 10.0
            off.append(np.abs(r["TH(1)"] - a * np.cos(omega * r.t)).max() / a)
            # the other rod moves with the mode's shape
            shape = np.abs(r["TH(2)"] + sign * np.sqrt(2) * a * np.cos(omega * r.t)).max() / a
            assert shape <= 2 * off[-1] + 1e-9
        assert off[0] <= 2e-4, (omega, off)
        assert 3.5 <= off[1] / off[0] <= 4.5, (omega, off)


def test_the_double_pendulum_conserves_its_energy(pendulum):
    meta, rhs, outputs = pendulum
    e = _integrate(rhs, outputs, meta)
    drift = np.max(np.abs(e - e[0])) / abs(e[0])
    assert drift <= 1e-9, drift


# The chain (examples/pendulum_chain.formac), from the Lagrangian.  With
# r_i = sum_{j<=i} L_j (sin th_j, -cos th_j) and mu_m = sum_{i>=m} m_i:
#     T = 1/2 sum_{j,k} M_jk w_j w_k,   M_jk = mu_max(j,k) L_j L_k cos(th_j - th_k)
#     V = -g sum_j mu_j L_j cos th_j
# and d/dt dT/dw_j - dT/dth_j + dV/dth_j = 0 is M w' = f with
#     f_j = -sum_k mu_max(j,k) L_j L_k sin(th_j - th_k) w_k**2 - g mu_j L_j sin th_j
# (the sum of dM_jk/dth_l w_l w_k - 1/2 dM_kl/dth_j w_k w_l leaves the w_k**2 terms).
# Kane's X*UDOT = Y is -M w' = -f.

def chain_by_lagrange(th, w, m, lengths, g):
    n = len(th)
    mu = np.cumsum(m[::-1])[::-1]  # mu[j] = sum of m[i] for i >= j
    big = np.maximum.outer(np.arange(n), np.arange(n))
    d = np.subtract.outer(th, th)
    mass = mu[big] * np.outer(lengths, lengths) * np.cos(d)
    f = -(mu[big] * np.outer(lengths, lengths) * np.sin(d)) @ w**2 - g * mu * lengths * np.sin(th)
    energy = 0.5 * w @ mass @ w - g * np.sum(mu * lengths * np.cos(th))
    return -mass, -f, energy


@pytest.mark.parametrize("n", [4, 6])
def test_the_chain_matches_the_lagrangian(tmp_path, n):
    constants = None if n == 4 else {"N": n}  # N = 4 is the script's own
    folder = derive("pendulum_chain.formac", tmp_path, constants=constants)
    meta, rhs, outputs = load(folder)
    assert meta["coordinates"] == [f"TH({j})" for j in range(1, n + 1)]
    assert meta["constants"] == ({} if n == 4 else {"N": n})
    labels = [k for k, _ in meta["parameters"]]
    rng = np.random.default_rng(n)
    for _ in range(10):
        th, w = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)
        m, lengths, g = rng.uniform(0.5, 2, n), rng.uniform(0.5, 2, n), rng.uniform(5, 15)
        values = {"G": g} | {f"M({j + 1})": m[j] for j in range(n)}
        values |= {f"L({j + 1})": lengths[j] for j in range(n)}
        p = [values[k] for k in labels]
        x, y, rates, _ = rhs(0.0, [*th, *w], p)
        np.testing.assert_allclose(x, x.T, rtol=0, atol=0)  # symmetric: X(J,K) = X(K,J)
        np.linalg.cholesky(-x)  # -X positive definite (raises otherwise)
        x_want, y_want, e_want = chain_by_lagrange(th, w, m, lengths, g)
        np.testing.assert_allclose(x, x_want, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(y, y_want, rtol=1e-11, atol=1e-11)
        np.testing.assert_allclose(rates, w, rtol=0, atol=0)
        assert outputs(0.0, [*th, *w], p)[0] == pytest.approx(e_want, rel=1e-12, abs=1e-11)


def test_the_chain_conserves_its_energy(tmp_path):
    meta, rhs, outputs = load(derive("pendulum_chain.formac", tmp_path))
    e = _integrate(rhs, outputs, meta)
    assert np.max(np.abs(e - e[0])) / abs(e[0]) <= 1e-9


@pytest.mark.slow
def test_model_py_is_the_same_whatever_the_hash_seed(tmp_path):
    code = ("import sys; from pathlib import Path; from formac.derivation import derive_model; "
            "p = Path(sys.argv[1]); "
            "f = derive_model(p.read_text(), p.name, constants={'N': 5}, folder=sys.argv[2]); "
            "sys.stdout.write((f / 'model.py').read_text() + (f / 'deck.f').read_text())")
    outs = []
    for seed in ("0", "1", "4242"):
        env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=str(REPO))
        r = subprocess.run([sys.executable, "-c", code, str(EXAMPLES / "pendulum_chain.formac"),
                            str(tmp_path / seed)], capture_output=True, text=True, env=env,
                           check=True)
        outs.append(r.stdout)
    assert outs[0] == outs[1] == outs[2] and "def rhs(t, y, p):" in outs[0]

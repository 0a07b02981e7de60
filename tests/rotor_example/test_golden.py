"""The rotor through the general path reproduces the numbers of rotor_example
before it (tests/data/rotor_golden/golden.json, recorded once by record.py
from the tree of main at 2037f3b, the same as 02c0d88 gives), and those numbers are
checked independently.

* ``formac simulate rotor_example/rotor.formac`` and ``python -m rotor_example
  simulate``: K(0) = 86.4500 N-m, H(0) = 365.7642 kg-m^2/s and theta every
  10 s equal to the recorded ones to 1e-9 rad;
* the recorded theta itself is the paper's Fig. 2 (0 at t = 0, between 0 and
  60 degrees, its peak of 57.6 degrees near t = 44 s) and agrees with an
  integration of the hand-written Newton-Euler equations and Eqs. 27-30
  (tests/rotor_example/newton_euler.py and kinematics.py, no generated code)
  to 1e-7 rad;
* every shipped scene keeps its numbers (theta where the report printed it,
  K and |H| at both ends, the work of its effect, the speeds at the end);
* work-precision: the explicit methods take the same right-hand sides to
  the same error as before at every point of the rotor's and the rigid
  body's ladders, and the fewest-calls winner of every error level among
  them is the same.  (LSODA is not compared point by point: it is not
  projected, and its steps react to rounding-level changes of the right-hand
  side; on the rotor its error at rtol 1e-10 moved from 3.9e-9 to 1.0e-8.
  The implicit methods agree to their Newton iterations.  Times are the
  machine's: benchmarks/work_precision.py measures them.)
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formac.cli import main as formac_main
from formac.numeric import precision
from rotor_example import effects as fx
from rotor_example.accuracy import LADDERS, make_problems
from rotor_example.cli import main as rotor_main
from rotor_example.params import PAPER_PARAMS
from rotor_example.scene import load_scene
from tests.rotor_example.kinematics import direction_cosines, euler_param_rates, theta
from tests.rotor_example.newton_euler import xy_newton_euler

GOLDEN = json.loads((Path(__file__).resolve().parents[1] / "data" / "rotor_golden" /
                     "golden.json").read_text())
THETA = np.array(GOLDEN["paper"]["theta_every_10s"])
SCRIPT = Path(__file__).resolve().parents[2] / "rotor_example" / "rotor.formac"


def test_formac_simulate_runs_the_papers_case(tmp_path, capsys):
    out = tmp_path / "run.json"
    assert formac_main(["simulate", str(SCRIPT), "--output-step", "10", "--json",
                        str(out)]) == 0
    printed = capsys.readouterr().out
    assert "KE(0) = 86.4500 " in printed and "HABS(0) = 365.7642 " in printed
    data = json.loads(out.read_text())
    assert data["status"] == 0 and data["t"] == [10.0 * k for k in range(11)]
    assert f"{data['KE'][0]:.4f}" == "86.4500" and f"{data['HABS'][0]:.4f}" == "365.7642"
    assert np.abs(np.array(data["THETA"]) - THETA).max() <= 1e-9
    for label in ("Q", "EPS(4)", "XB(3)", "U(4)", "H(1)", "WF"):  # every name of the script
        assert len(data[label]) == 11


def test_the_general_model_takes_the_same_steps_as_before():
    """Without the work integrals (two more states, which change the error
    norm) the script's model takes rotor_example's steps before it: the same
    right-hand sides, theta to rounding, the same drift of K and |H|, the same
    Euler parameters and position every 10 s."""
    from formac.numeric import load_model

    g = GOLDEN["paper"]
    r = load_model(str(SCRIPT)).simulate(t_end=100.0, output_step=0.1,
                                         outputs=["THETA", "KE", "HABS"])
    assert r.success and r.nfev == g["nfev"]
    assert np.abs(r.THETA[::100] - THETA).max() <= 1e-12
    assert r.drift["KE"] <= 1e-9 and r.drift["HABS"] <= 1e-9
    assert r.drift["KE"] == pytest.approx(g["K_drift"], rel=1e-2)
    assert r.drift["HABS"] == pytest.approx(g["H_drift"], rel=1e-2)
    assert np.abs(r.U[:, -1] - g["u_end"]).max() <= 1e-10
    assert np.abs(r.EPS[:, ::100].T - g["quat_every_10s"]).max() <= 1e-9
    assert np.abs(r.XB[:, ::100].T - g["x_every_10s"]).max() <= 1e-7


def test_the_rotor_command_line_runs_the_papers_case(tmp_path, capsys):
    out = tmp_path / "run.json"
    assert rotor_main(["simulate", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "K(0) = 86.4500 N-m      largest drift" in printed
    assert "H(0) = 365.7642 kg-m^2/s largest drift" in printed
    data = json.loads(out.read_text())
    assert set(data) == {"t", "theta", "K", "H", "q", "u", "quat", "units", "status",
                         "message"}
    # paper.toml's output_step is 0.1 s: 1001 times, each once, exactly k/10
    assert data["t"] == [k / 10 for k in range(1001)]
    assert data["units"]["theta"] == "rad" and data["units"]["u"][3] == "rad/s"
    assert np.abs(np.array(data["theta"][::100]) - THETA).max() <= 1e-9
    lines = printed.splitlines()
    head = next(i for i, line in enumerate(lines) if "theta (deg)" in line)
    rows = [line.split() for line in lines[head + 1: head + 12]]
    assert [float(t) for t, _ in rows] == [10.0 * k for k in range(11)]
    assert np.abs(np.radians([float(d) for _, d in rows]) - THETA).max() <= 1e-6  # 4 decimals


def test_the_recorded_theta_is_fig_2():
    r = GOLDEN["paper"]
    assert r["K"][0] == pytest.approx(86.45, abs=5e-5) and r["H"][0] == pytest.approx(
        365.7642, abs=5e-5)
    deg = np.degrees(THETA)
    assert deg[0] == 0.0 and np.all((deg >= 0) & (deg <= 60.0))
    assert deg[4] == pytest.approx(32.65, abs=0.01) and deg[5] == pytest.approx(8.59, abs=0.01)


@pytest.mark.slow
def test_the_recorded_theta_is_the_newton_euler_motion():
    """q, u from X u' = Y of the hand-written reference, the Euler parameters by
    Eqs. 27-30, theta by Eq. 43: no generated code."""
    p = PAPER_PARAMS

    def f(t, y):
        q, u, eps = y[0], y[1:8], y[8:12]
        X, Y = xy_newton_euler(q, u, p)
        return np.concatenate([[u[3]], np.linalg.solve(X, Y), euler_param_rates(u[:3], eps)])

    y0 = np.r_[0.0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1]
    sol = solve_ivp(f, (0.0, 100.0), y0, method="DOP853", rtol=1e-11, atol=1e-13,
                    t_eval=np.arange(0.0, 100.1, 10.0))
    assert sol.success
    eps = sol.y[8:12] / np.linalg.norm(sol.y[8:12], axis=0)
    ref = theta(direction_cosines(eps.T))
    assert np.abs(ref - THETA).max() <= 1e-7


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(GOLDEN["scenes"]))
def test_every_shipped_scene_keeps_its_numbers(name):
    g = GOLDEN["scenes"][name]
    sc = load_scene(f"{name}.toml")
    sc = sc.with_options(outputs=tuple(dict.fromkeys((*sc.outputs, "u", "K", "H", "work"))))
    general = sc.general()
    model = sc.model()
    times = [t for t, _ in g["theta"]]
    options = general.simulate_options()
    options["output_step"] = None  # the times the report printed
    r = model.model.simulate(**options, t_eval=sorted({*times, sc.t_end}))
    assert r.success, r.message
    th = np.array([r.THETA[list(r.t).index(t)] for t in times])
    assert np.abs(th - [v for _, v in g["theta"]]).max() <= 1e-9
    for label, (start, end) in (("KE", g["K"]), ("HABS", g["H"])):
        assert r[label][0] == pytest.approx(start, rel=1e-12, abs=1e-12)
        assert r[label][-1] == pytest.approx(end, rel=1e-9, abs=1e-9)
    assert np.abs(r.U[:, -1] - g["u_end"]).max() <= 1e-9
    assert set(g["work"]) == {e for e in sc.effect_names if e not in fx.LOADS}
    for effect, w in g["work"].items():
        assert r[fx.EFFECTS[effect].work][-1] == pytest.approx(w, rel=1e-8)


@pytest.fixture(scope="module")
def work_precision():
    explicit = ("RK45", "DOP853", "RK4", "LieRK4")
    out = {}
    for problem in make_problems(["rotor", "rigid"]):
        ladders = {m: v for m, v in LADDERS[problem.name].items() if m in explicit}
        out[problem.name] = precision.run_problem(problem, ladders, repeats=1)
    return out


def _old(name):
    return {(p["method"], p["setting"]): p for p in GOLDEN["work_precision"][name]}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["rotor", "rigid"])
def test_work_precision_of_the_explicit_methods_is_unchanged(work_precision, name):
    old = _old(name)
    for p in work_precision[name]:
        o = old[(p.method, p.setting)]
        assert p.status == o["status"] == 0
        assert p.rhs_calls == o["rhs_calls"], (p.method, p.setting)
        assert abs(p.error - o["error"]) <= 1e-3 * o["error"] + 2e-13, (p.method, p.setting)
    explicit = {p.method for p in work_precision[name]}
    recorded = [precision.Point(name, p["method"], p["setting"], "", p["error"], math.nan,
                                0.0, [], p["rhs_calls"], 0, {}, p["status"], "")
                for p in GOLDEN["work_precision"][name] if p["method"] in explicit]
    for new, before in zip(precision.winners(work_precision[name]),
                           precision.winners(recorded), strict=True):
        assert [(r["method"], r["setting"]) for r in new["by_rhs_calls"]] == \
            [(r["method"], r["setting"]) for r in before["by_rhs_calls"]], new["level"]

"""``formac simulate`` and ``formac accuracy`` on the example models.

The examples conserve their energy E (a closed-form law of the motion, not
an earlier output of the code); a model whose X becomes singular stops with
the named status at the time worked out by hand; every error is one line
``FILE:LINE:COLUMN: message`` (where there is a place) with exit status 2,
and no half-written file is left.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from formac.cli import main

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"
DOUBLE = str(EXAMPLES / "double_pendulum.formac")
CHAIN = str(EXAMPLES / "pendulum_chain.formac")

# X(1,1) = -COS(Q): with Q = t (U = 1, no force) -X stops being positive
# definite at t = pi/2.
SINGULAR = """\
COORDINATE(Q = U); SPEED(U);
INITIAL(U = 1);
LET(X(1,1) = -COS(Q); Y(1) = 0);
DYNAMICS(X, Y, SPD);
TIME(T, 3);
OUTPUT(C = COS(Q));
"""


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FORMAC_CACHE", str(tmp_path / "cache"))


def run(capsys, *argv):
    code = main(["simulate", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def drift(values) -> float:
    v = np.asarray(values)
    return float(np.abs(v / v[0] - 1).max())


def test_the_double_pendulum_keeps_its_energy(tmp_path, capsys):
    js = tmp_path / "dp.json"
    code, out, _ = run(capsys, DOUBLE, "--rtol", "1e-10", "--json", js)
    assert code == 0
    data = json.loads(js.read_text())
    assert data["status"] == 0 and data["t"] == [float(k) for k in range(11)]
    assert set(data) >= {"TH(1)", "TH(2)", "W(1)", "W(2)", "E", "message"}
    assert drift(data["E"]) <= 1e-9
    assert "E(0) = " in out and "units: those of the script" in out


def test_the_chain_of_any_length_keeps_its_energy(tmp_path, capsys):
    for n in (4, 6):
        js = tmp_path / f"chain{n}.json"
        args = [CHAIN, "--json", js, "--output-step", "0.5"] + (["--set", f"N={n}"] if n != 4
                                                                  else [])
        code, _, _ = run(capsys, *args)
        assert code == 0
        data = json.loads(js.read_text())
        assert f"W({n})" in data and f"W({n + 1})" not in data
        assert drift(data["E"]) <= 1e-9
    # a parameter set for the run, from the command line and from a file
    params = tmp_path / "p.toml"
    params.write_text("G = 1.62\nM = [1, 2, 1, 2]\n")
    js = tmp_path / "moon.json"
    assert run(capsys, CHAIN, "--params", params, "--set", "L(1)=2", "--json", js)[0] == 0
    moon = json.loads(js.read_text())
    earth = json.loads((tmp_path / "chain4.json").read_text())
    assert moon["E"][0] != earth["E"][0] and drift(moon["E"]) <= 1e-9


def test_a_singular_x_stops_the_run_with_a_named_status(tmp_path, capsys):
    script = tmp_path / "singular.formac"
    script.write_text(SINGULAR)
    js = tmp_path / "s.json"
    code, out, _ = run(capsys, script, "--output-step", "0.1", "--json", js)
    assert code == 1
    data = json.loads(js.read_text())
    assert data["status"] == -3 and "not positive definite" in data["message"]
    t_stop = float(data["message"].split("t = ")[1].split()[0])
    assert abs(t_stop - math.pi / 2) <= 1e-5
    assert data["t"][-1] <= math.pi / 2 and all(math.isfinite(v) for v in data["C"])
    assert "status -3 (X singular or ill-conditioned)" in out


def test_files_an_effect_and_a_scene(tmp_path, capsys):
    rotor = REPO / "rotor_example" / "rotor.formac"
    friction = REPO / "rotor_example" / "effects" / "hinge_friction.formac"
    csv, png = tmp_path / "r.csv", tmp_path / "r.png"
    code, out, _ = run(capsys, rotor, "--effect", friction, "--set", "CH=0.5", "--t-end", "5",
                       "--csv", csv, "--plot", png)
    assert code == 0
    assert "HABS(0) = 365.7642" in out and "KE(0)" not in out  # friction keeps H only
    assert "WC at the end: " in out
    head = csv.read_text().splitlines()[0].split(",")
    assert head[:2] == ["t", "Q"] and "WC" in head and "THETA" in head
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    scene = tmp_path / "dp.toml"
    scene.write_text(f'[scene]\nmodel = "{DOUBLE}"\nt_end = 2.0\n[parameters]\nG = 1.62\n'
                     '[initial]\nW = [0.5, -0.5]\n[integrator]\nmethod = "RK4"\nstep = 0.01\n')
    js = tmp_path / "dp.json"
    assert run(capsys, "--scene", scene, "--json", js)[0] == 0
    data = json.loads(js.read_text())
    assert data["t"][-1] == 2.0 and data["W(1)"][0] == 0.5 and drift(data["E"]) <= 1e-7


@pytest.mark.parametrize(("argv", "message"), [
    ([CHAIN, "--set", "FOO=1"], "--set FOO=...: FOO is neither a PL/I variable the script "
                                "assigns (N: outside constants of the derivation) nor a "
                                "parameter of the model pendulum_chain (G, M(1..4), L(1..4)"),
    ([CHAIN, "--set", "N"], "--set N: expected NAME=VALUE"),
    ([CHAIN, "--plot", "x.pdf"], "--plot x.pdf: the plot is a PNG or JPEG image; give a file "
                                 "name ending in .png or .jpg or .jpeg"),
    ([CHAIN, "--method", "EULER"], "`method` must be one of RK45, DOP853"),
    ([CHAIN, "--step", "0.1"], "--step is only used by the fixed-step methods (RK4, LieRK4, "
                               "Midpoint); --method DOP853 chooses its own steps"),
    ([CHAIN, "--method", "RK4"], "--method RK4 is a fixed-step method: give its step with "
                                 "--step H"),
    ([CHAIN, "--set", "N=2.5"], "pendulum_chain.formac:14:1: N = ...: the value of N set from "
                                "outside must be an integer, got 2.5"),
    (["no_such.formac"], "no_such.formac: no such script"),
    ([], "give the script to simulate (SCRIPT.formac) or a scene (--scene)"),
])
def test_errors_are_one_line_and_status_2(argv, message, capsys):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and message in err, err


def test_errors_in_files_have_their_place(tmp_path, capsys):
    script = tmp_path / "bad.formac"
    script.write_text("COORDINATE(Q = U); SPEED(U);\nLET(X(1,1) = -1; Y(1) = -K*Q);\n"
                      "DYNAMICS(X, Y);\n")
    code, _, err = run(capsys, script)
    assert code == 2 and err.startswith(f"{script}:3:1: ") and err.count("\n") == 1
    params = tmp_path / "p.toml"
    params.write_text("G = 1.62\nMASS = 3\nL = [1, 2]\n")
    code, _, err = run(capsys, CHAIN, "--params", params)
    assert code == 2
    lines = err.splitlines()
    assert lines[0].startswith(f"{params}:2:1: unknown parameter `MASS`")
    assert lines[1].startswith(f"{params}:3:5: `L` takes 4 numbers")


def test_accuracy_reports_a_winner_per_level(tmp_path, capsys):
    js = tmp_path / "wp.json"
    assert main(["accuracy", DOUBLE, "--methods", "DOP853,RK4", "--quick", "--quiet",
                 "--error", "E", "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "quickest method" in out
    data = json.loads(js.read_text())
    entry = data["problems"]["double_pendulum"]
    assert {p["method"] for p in entry["points"]} == {"DOP853", "RK4"}
    assert entry["winners"][0]["ranking"]  # someone reaches 1e-2


@pytest.mark.slow
def test_ctrl_c_stops_without_a_traceback_or_a_file(tmp_path):
    js = tmp_path / "long.json"
    env = dict(os.environ, PYTHONPATH=str(REPO), FORMAC_CACHE=str(tmp_path / "c"))
    subprocess.run([sys.executable, "-m", "formac", "simulate", CHAIN, "--t-end", "0.1"],
                   env=env, capture_output=True, check=True, timeout=300)  # derive first
    proc = subprocess.Popen([sys.executable, "-m", "formac", "simulate", CHAIN, "--t-end",
                             "1e6", "--json", str(js)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err and "interrupted" in err
    assert not js.exists() and not list(tmp_path.glob(".formac-*"))

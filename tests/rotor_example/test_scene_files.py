"""Scene files: errors with file, line and column; the ``--scene`` commands.

Every bad scene is refused before anything is derived or integrated, with one
line ``FILE:LINE:COLUMN: message`` naming what is allowed, and exit status 2
from the command line.
"""

import json
import os
import subprocess
import sys
import types
from pathlib import Path

import pytest

from rotor_example.cli import main
from rotor_example.scene import SceneError, load_scene, parse_scene

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("FORMAC_CACHE", str(folder))
    return folder


# (scene text, (line, column) of the error, fragments of the message)
BAD = [
    ('[scene]\nt_end = 10.0\n\n[effects.hinge_fricton]\nc = 0.1\n',
     (4, 1), ['unknown effect `hinge_fricton`', 'allowed: external_force', 'rotor_locked']),
    ('[bodies]\nMB = 500.0\nmass = 3\n',
     (3, 1), ['unknown key `mass` in [bodies]', 'allowed: MB, MR, BETA, RHO, B, R']),
    ('[effects.hinge_friction]\n',
     (1, 1), ['needs `c`']),
    ('[effects.hinge_friction]\nc = "big"\n',
     (2, 5), ['`c` must be a number, got string']),
    ('[effects.hinge_friction]\nc = -1\n',
     (2, 5), ['`c` must be at least 0']),
    ('[initial]\nu = [0, 0, 0, "x", 0, 0, 0]\n',
     (2, 15), ['`u` component 4 must be a number']),
    ('[scene]\nt_end = = 3\n',
     (2, 9), ['Invalid value']),
    ('[sceen]\nt_end = 3.0\n',
     (1, 1), ['unknown table [sceen]', 'allowed: scene, bodies']),
    ('[outputs]\nquantities = ["theta", "energy"]\n',
     (2, 24), ["unknown output 'energy'", 'allowed: theta, q, u, quaternion, x, K, H, work, cond']),
    ('[integrator]\nmethod = "EULER"\n',
     (2, 10), ['`method` must be one of RK45, DOP853']),
    ('[initial]\nu = [0, 0, 0, 1.0, 0, 0, 0]\n[effects.rotor_locked]\n',
     (2, 15), ['with rotor_locked the initial u4 must be 0']),
    ('[effects.rotor_locked]\n',
     (1, 1), ['initial u4 must be 0']),
    ('[initial]\nu = [0, 0, 0, 0, 0, 0, 0]\n[effects]\nrotor_locked = true\n'
     '[effects.hinge_motor]\ntorque = 1.0\n',
     (5, 1), ['hinge_motor cannot be switched on with rotor_locked']),
    ('[effects.hinge_motor]\nmode = "pd"\nrate = 1.0\n',
     (1, 1), ["mode = 'pd' needs `kd`"]),
    ('[effects.hinge_motor]\nmode = "pd"\nrate = 1.0\nkd = 1.0\ntorque = 2.0\n',
     (5, 1), ["`torque` is not used with mode = 'pd'"]),
    ('[effects.external_force]\ntimes = [0, 5, 4]\nvalues = [[0, 0, 0], [1, 0, 0], [0, 0, 0]]\n',
     (2, 16), ['`times` must increase strictly']),
    ('[effects.external_force]\nvalue = [1, 0, 0]\ntimes = [0, 1]\nvalues = [[0,0,0],[1,0,0]]\n',
     (1, 1), ['either `value` or `times` and `values`']),
    ('[effects.external_torque]\nvalue = [1, 0]\n',
     (2, 9), ['`value` must have 3 numbers']),
    ('[effects.external_torque]\nvalue = [1, 0, 0]\non = [[2.0, 1.0]]\n',
     (3, 7), ['must end after it starts']),
    ('[effects.gravity_gradient]\nradius = 7e6\nradial = [0, 0, 1]\n',
     (3, 10), ['`radial` must be perpendicular to `normal`']),
    ('[effects.gravity_gradient]\nradius = 0\n',
     (2, 10), ['`radius` must be positive']),
    ('[initial]\nquaternion = [0, 0, 0, 2]\n',
     (2, 14), ['unit norm']),
    ('[effects]\nhinge_friction = { c = -2.0 }\n',
     (2, 24), ['`c` must be at least 0']),
    ('[effects]\nhinge_friction = 3\n',
     (2, 18), ['must be a table']),
    ('[integrator]\nstep = 0.01\n',
     (2, 8), ['only used by, method = "RK4"']),
    ('[bodies]\nBETA = [1.0, 1.0, 5.0]\n',
     (2, 8), ['not the inertia of a rigid body']),
    ('[scene]\nt_end = true\n',
     (2, 9), ['`t_end` must be a number, got boolean true']),
    ('[scene]\nt_end = -5\n',
     (2, 9), ['`t_end` must be positive']),
]


@pytest.mark.parametrize(("text", "where", "fragments"), BAD, ids=[b[2][0][:40] for b in BAD])
def test_a_bad_scene_names_the_place_and_the_allowed_names(text, where, fragments, cache):
    with pytest.raises(SceneError) as err:
        parse_scene(text, "bad.toml")
    e = err.value
    assert (e.line, e.column) == where, str(e)
    assert str(e).startswith(f"bad.toml:{e.line}:{e.column}: ")
    for frag in fragments:
        assert frag in str(e)
    assert "\n" not in str(e)
    assert not cache.exists()  # nothing was derived


def test_the_cli_reports_one_line_and_exit_status_2(tmp_path, capsys, cache):
    path = tmp_path / "bad.toml"
    path.write_text("[scene]\nt_end = 10.0\n[effects.hinge_friction]\nc = -0.5\n")
    for command in ("simulate", "derive", "run"):
        assert main([command, "--scene", str(path)]) == 2
        out, err = capsys.readouterr()
        assert out == ""
        assert err == f"{path}:4:5: `c` must be at least 0, got -0.5\n"
    assert not cache.exists()
    assert main(["simulate", "--scene", str(tmp_path / "missing.toml")]) == 2
    assert "cannot read the scene" in capsys.readouterr().err


def test_python_dash_m_has_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[effects.magnetic]\nstrength = 1\n")
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-m", "rotor_example", "simulate", "--scene",
                           str(path)], capture_output=True, text=True, env=env, cwd=REPO,
                          timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith(f"{path}:1:1: unknown effect `magnetic`; allowed: ")

def test_derive_scene_writes_only_its_effects(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["derive", "--scene", "damped_rotor.toml", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "effects hinge_friction" in printed
    from rotor_example.model import SCRIPT

    assert (out / "program.formac").read_text() == SCRIPT.read_text()  # composed, not edited
    assert "ACTIVE_FORCES: EFFECT" in (out / "effects" / "hinge_friction.formac").read_text()
    meta = json.loads((out / "model.json").read_text())
    assert [Path(e).name for e in meta["effects"]] == ["hinge_friction.formac"]
    labels = [label for label, _ in meta["parameters"]]
    assert "CH" in labels and "F(1)" not in labels and meta["constants"]["F(1)"] == 0
    assert "RATE(WC) = -CH*U(4)**2" in (out / "outputs.txt").read_text()


def test_simulate_scene_writes_the_requested_outputs(tmp_path, capsys):
    js, cs = tmp_path / "r.json", tmp_path / "r.csv"
    assert main(["simulate", "--scene", "damped_rotor.toml", "--t-end", "3", "--json", str(js),
                 "--csv", str(cs)]) == 0
    printed = capsys.readouterr().out
    assert "work done by hinge_friction" in printed
    data = json.loads(js.read_text())
    assert set(data) == {"t", "theta", "u", "K", "H", "work_hinge_friction", "units",
                         "status", "message"}
    # damped_rotor.toml's output_step is 0.1 s: t = 0, 0.1, ..., 3, each once
    assert data["t"] == [k / 10 for k in range(31)]
    assert data["units"] == {"t": "s", "theta": "rad", "K": "N-m", "H": "kg-m^2/s",
                             "u": ["rad/s"] * 4 + ["m/s"] * 3, "work_hinge_friction": "N-m"}
    lines = cs.read_text().splitlines()
    assert lines[0] == ("t[s],theta[rad],K[N-m],H[kg-m^2/s],u1[rad/s],u2[rad/s],u3[rad/s],"
                        "u4[rad/s],u5[m/s],u6[m/s],u7[m/s],work_hinge_friction[N-m]")
    assert [float(row.split(",")[0]) for row in lines[1:]] == data["t"]
    # friction only takes energy out: K(t) - K(0) = work(t) (<= 0), the report's balance
    assert "work-energy balance: K(0) = 86.4500 N-m" in printed
    assert "largest drift" not in printed.split("H(0)")[0]  # no K drift line for it


def test_plain_simulate_is_the_paper_case(capsys):
    assert main(["simulate", "--t-end", "2"]) == 0
    out = capsys.readouterr().out
    assert "K(0) = 86.4500 N-m      largest drift" in out
    assert "H(0) = 365.7642 kg-m^2/s largest drift" in out


def test_accuracy_is_handed_its_arguments(monkeypatch):
    seen = []
    fake = types.ModuleType("rotor_example.accuracy")
    fake.accuracy_main = lambda argv: seen.append(argv) or 0
    monkeypatch.setitem(sys.modules, "rotor_example.accuracy", fake)
    assert main(["accuracy", "--rtol", "1e-6", "--quick"]) == 0
    assert seen == [["--rtol", "1e-6", "--quick"]]


def test_load_scene_finds_shipped_scenes_by_name():
    assert load_scene("paper.toml").name == "paper"
    # a bare name without its suffix is the shipped file of that name
    assert load_scene("spin_up").source == load_scene("spin_up.toml").source
    assert load_scene("spin_up").name == "spin_up"
    assert Path(load_scene("spin_up").source).parts[-2:] == ("scenes", "spin_up.toml")
    for missing in ("no_such_scene.toml", "no_such_scene"):
        with pytest.raises(SceneError, match="cannot read"):
            load_scene(missing)


def test_the_deck_of_every_effect_compiles(tmp_path):
    from rotor_example.model import load_model
    from tests.conftest import installed

    gfortran = installed("gfortran", "the generated decks are not compiled")

    every = ("external_force", "external_torque", "hinge_motor", "hinge_friction",
             "hinge_spring", "gravity_gradient")
    for effects in (every, ("rotor_locked", "gravity_gradient")):
        m = load_model(effects, scene=True)
        out = tmp_path / f"{len(effects)}.o"
        proc = subprocess.run([gfortran, "-c", "-std=legacy", str(m.folder / "deck.f"), "-o",
                               str(out)], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr

"""The rotor command line's outputs and options, as a new user meets them: each
output time once at the scene's ``output_step``, units in every file, a plot
titled by its scene in the format of its suffix, the work-energy balance of a
driven scene, ``--debug`` on either side of the command, ``--step`` against
the method, ``run --no-cache`` without a cache."""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest

from rotor_example.cli import _presentation, main
from rotor_example.scene import SCENES, load_scene


def test_the_gravity_gradient_scene_samples_the_rotor_turn_finely():
    # the rotor spins at u4 = 0.5 rad/s relative to B: theta's period is
    # 2 pi / 0.5 = 12.57 s; a sample every 10 s aliased it.  Well under half.
    scene = tomllib.loads((SCENES / "gravity_gradient.toml").read_text())
    period = 2 * math.pi / scene["initial"]["u"][3]
    assert scene["scene"]["output_step"] <= period / 8


def test_spin_up_files_have_each_time_once_and_the_balance(tmp_path, capsys):
    js, cs = tmp_path / "s.json", tmp_path / "s.csv"
    assert main(["simulate", "--scene", "spin_up.toml", "--t-end", "5", "--json", str(js),
                 "--csv", str(cs)]) == 0
    printed = capsys.readouterr().out
    data = json.loads(js.read_text())
    assert data["t"] == [k / 10 for k in range(51)]  # output_step 0.1 s, each time once
    assert data["units"]["work_hinge_motor"] == "N-m" and data["units"]["theta"] == "rad"
    rows = cs.read_text().splitlines()
    assert rows[0].startswith("t[s],theta[rad],K[N-m],H[kg-m^2/s],u1[rad/s]")
    assert len(rows) == 52 and len({r.split(",")[0] for r in rows[1:]}) == 51
    # The motor torque is internal (H stays 0) and its work is all of K's change:
    # K(t) - K(0) = W(t), K(0) = 0 (at rest).  Check the files against each other.
    K, W = np.array(data["K"]), np.array(data["work_hinge_motor"])
    assert K[0] == 0 and np.abs(K - K[0] - W).max() <= 1e-6 * K.max()
    assert "inf relative" not in printed and "(absolute: it starts at 0)" in printed
    line = next(x for x in printed.splitlines() if x.startswith("work-energy balance"))
    assert "K(0) = 0.0000 N-m" in line and "(work done by hinge_motor)" in line
    assert f"K(end) - K(0) = {K[-1]:.6g} N-m, work done = {W[-1]:.6g} N-m" in line
    assert "K(0) = 0.0000 N-m      largest drift" not in printed


def test_the_paper_scene_file_has_the_state():
    js = load_scene("paper.toml").outputs
    assert {"q", "u", "quaternion"} <= set(js)


@pytest.mark.parametrize(("scene", "title"), [
    ("paper.toml", "the paper's case (Levinson 1977, Fig. 2)"),
    ("spin_up.toml", "scene spin_up"), ("damped_rotor.toml", "scene damped_rotor"),
    ("gravity_gradient.toml", "scene gravity_gradient")])
def test_each_plot_is_titled_by_its_scene(scene, title):
    assert _presentation(load_scene(scene)).title == title


def test_plot_suffix_chooses_the_format(tmp_path, capsys):
    jpg, png = tmp_path / "t.jpg", tmp_path / "t.png"
    assert main(["simulate", "--t-end", "1", "--plot", str(jpg)]) == 0
    assert main(["simulate", "--t-end", "1", "--plot", str(png)]) == 0
    assert jpg.read_bytes()[:3] == b"\xff\xd8\xff"  # JPEG's start-of-image marker
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    capsys.readouterr()
    assert main(["simulate", "--t-end", "1", "--plot", str(tmp_path / "t.gif")]) == 2
    err = capsys.readouterr().err
    assert "the plot is a PNG or JPEG image; give a file name ending in .png or .jpg" in err
    assert not (tmp_path / "t.gif").exists()


@pytest.mark.parametrize("argv", [["--debug", "simulate", "--t-end", "-1"],
                                  ["simulate", "--t-end", "-1", "--debug"]])
def test_debug_before_or_after_the_command(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.endswith("`t_end` must be a positive finite number, "
                                               "got -1.0\n")


def test_step_against_the_method(capsys):
    assert main(["simulate", "--method", "RK4", "--t-end", "1"]) == 2
    assert "--method RK4 is a fixed-step method: give its step with --step H" in \
        capsys.readouterr().err
    assert main(["simulate", "--step", "0.01", "--t-end", "1"]) == 2
    assert "--step is only used by the fixed-step methods" in capsys.readouterr().err
    assert main(["simulate", "--method", "RK4", "--step", "0.01", "--t-end", "1"]) == 0


def test_run_without_the_cache_names_no_cache(capsys):
    assert main(["run", "--no-cache", "--t-end", "1"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.endswith("(derived now, the cache not used)") and "cache /" not in first


def test_a_scene_reports_every_error_of_its_file(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('[scene]\nname = 3\nt_end = -1\n[bodies]\nMB = "x"\nFOO = 1\n'
                    '[effects.hinge_motor]\nmode = "zz"\n[outputs]\n'
                    'quantities = ["theta", "nope"]\n')
    assert main(["simulate", "--scene", str(path)]) == 2
    out, err = capsys.readouterr()
    # line:column of each value (or key) counted by hand in the text above
    where = [line.split(": ")[0] for line in err.splitlines()]
    assert out == "" and where == [f"{path}:{p}" for p in ("2:8", "3:9", "5:6", "6:1", "8:8",
                                                             "10:24")]
    assert "unknown key `FOO` in [bodies]" in err and "unknown output 'nope'" in err


def test_gravity_gradient_reports_its_conserved_integral_and_the_balance(capsys):
    assert main(["simulate", "--scene", "gravity_gradient.toml", "--t-end", "20"]) == 0
    out = capsys.readouterr().out
    # the gravity-gradient torque changes H and K: no drift line for either;
    # the Jacobi integral is what is conserved, and K's change is the torque's work
    assert "Jacobi integral: largest drift " in out and "work-energy balance: K(0)" in out
    assert "H(0)" not in out and "K(0) = 21.5542 N-m      largest drift" not in out

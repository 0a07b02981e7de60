"""``formac sweep``.

* the command writes the table the Python form gives (CSV, JSON with the
  summary, npz) and prints the summary; ``--samples`` and ``--seed``
  override the scene's;
* every error of a sweep scene at its place, one line each, exit status 2,
  no traceback; a wrong plot name before any run;
* Ctrl-C during a sweep on two local processes: status 130, one line, no
  traceback, no table written, no worker left running.

(The rotor's dispersion scene and ``python -m rotor_example sweep``:
tests/rotor_example/test_dispersion.py.)
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from formac.cli import main
from formac.numeric.sweep import load_sweep
from tests.numeric import folders

REPO = Path(__file__).resolve().parents[2]

OSCILLATORS = """\
[scene]
name = "springs"
model = "oscillator"
t_end = 3.0
output_step = 0.5

[sweep]
samples = 8
seed = 11

[sweep.parameters]
K = {distribution = "uniform", low = 4.0, high = 12.0}

[sweep.initial]
Q = {distribution = "values", values = [0.5, 1.0]}

[sweep.collect]
final = ["Q"]
drift = ["E"]
"""


@pytest.fixture
def scene(tmp_path):
    folders.write(tmp_path / "oscillator", "oscillator")
    path = tmp_path / "springs.toml"
    path.write_text(OSCILLATORS)
    return path


def test_the_command_writes_the_table_of_the_python_form(scene, tmp_path, capsys):
    files = {s: tmp_path / f"table.{s}" for s in ("csv", "json", "npz")}
    assert main(["sweep", str(scene), "--csv", str(files["csv"]), "--json", str(files["json"]),
                 "--npz", str(files["npz"])]) == 0
    out = capsys.readouterr().out
    r = load_sweep(scene).run()
    assert files["csv"].read_text() == r.csv_text()
    assert files["json"].read_text() == r.json_text()
    assert files["npz"].read_bytes() == r.npz_bytes()
    assert out.startswith("sweep springs: 8 trajectories, 8 succeeded, 0 failed\n")
    assert out.endswith("".join(f"wrote {files[s]}\n" for s in ("csv", "json", "npz")))
    assert "Q.final" in out and "E.drift" in out
    w = np.sqrt(r["K"] / 2.0)  # the oscillator's M = 2
    assert np.abs(r["Q.final"] - r["Q"] * np.cos(3.0 * w)).max() <= 1e-7
    # --samples and --seed over the scene's
    assert main(["sweep", str(scene), "--samples", "3", "--seed", "12", "--json",
                 str(files["json"])]) == 0
    doc = json.loads(files["json"].read_text())
    assert len(doc["rows"]) == 3
    assert doc["rows"][0][1] != r["K"][0]  # another seed: other draws


def test_every_error_of_a_sweep_scene_is_one_located_line(scene, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(OSCILLATORS.replace('low = 4.0, high = 12.0', 'low = 4.0, high = 1.0')
                   .replace("seed = 11", "seed = -1"))
    assert main(["sweep", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [
        f"{bad}:9:8: `seed` must be 0 or more, got -1",
        f"{bad}:12:50: an impossible distribution: `high` must be above `low`, got the "
        "interval [4, 1]"]
    unknown = tmp_path / "unknown.toml"
    unknown.write_text(OSCILLATORS.replace("K = {", "KK = {"))
    assert main(["sweep", str(unknown)]) == 2
    err = capsys.readouterr().err
    assert err == f"{unknown}:12:1: unknown parameter `KK`; the model oscillator has M, K\n"
    assert main(["sweep", str(scene), "--plot", str(tmp_path / "h.jpg")]) == 2
    assert "the plot is a PNG image" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2
    assert "cannot read the sweep" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["sweep", str(scene), "--workers", "0"])


def test_progress_is_reported_within_a_chunk_and_changes_nothing(scene, monkeypatch):
    """One chunk of 8 trajectories, its progress reported at every lockstep
    step (the interval between two reports set to 0): the trajectories' worth
    done rises through values below 8 before the chunk ends, never falls, and
    ends at 8/8; the table is the one computed without progress."""
    from formac.numeric import sweep as sweep_mod

    monkeypatch.setattr(sweep_mod, "PROGRESS_EVERY", 0.0)
    seen = []
    with_progress = load_sweep(scene).run(progress=lambda done, total: seen.append((done, total)))
    assert {total for _, total in seen} == {8}
    done = [d for d, _ in seen]
    assert done == sorted(done) and done[-1] == 8
    within = {d for d in done if 0 < d < 8}
    assert len(within) >= 10, done  # the lockstep steps of the one chunk, not chunk ends
    assert with_progress.csv_text() == load_sweep(scene).run().csv_text()


@pytest.mark.slow
def test_the_progress_bar_is_drawn_and_changes_nothing(scene, tmp_path):
    """A run of a few seconds (the bar shows after a second): with
    FORMAC_PROGRESS=1, as a terminal would have it, the bar is drawn and ends
    at 100 %; without a terminal nothing is drawn; the table is the same."""
    long = tmp_path / "long.toml"
    long.write_text(OSCILLATORS.replace("t_end = 3.0", "t_end = 100.0"))
    env = dict(os.environ, PYTHONPATH=str(REPO))
    env.pop("FORMAC_PROGRESS", None)
    tables = {}
    for shown in ("1", None):
        table = tmp_path / f"t{shown}.csv"
        run_env = dict(env, FORMAC_PROGRESS=shown) if shown else env
        proc = subprocess.run([sys.executable, "-m", "formac", "sweep", str(long), "--csv",
                               str(table)], cwd=tmp_path, env=run_env, capture_output=True,
                              timeout=600)
        err = proc.stderr.decode()  # (bytes: text mode would turn the bar's \r into \n)
        assert proc.returncode == 0, err
        tables[shown] = table.read_text()
        bars = [line for line in err.split("\r") if line.startswith("[")]
        if shown:
            assert bars and bars[-1].startswith("[" + "#" * 30 + "] 100.0%  8/8 trajectories")
        else:
            assert err == ""
    assert tables["1"] == tables[None] == load_sweep(long).run().csv_text()


def _children(pid: int) -> list:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) / os.sysconf("SC_CLK_TCK")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux's /proc")
def test_ctrl_c_ends_a_sweep_on_local_processes_without_a_traceback(scene, tmp_path):
    long = tmp_path / "long.toml"
    long.write_text(OSCILLATORS.replace("t_end = 3.0", "t_end = 1e5")
                    .replace("samples = 8", "samples = 4000"))
    table = tmp_path / "t.csv"
    env = dict(os.environ, PYTHONPATH=str(REPO), PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "formac", "sweep", str(long), "--workers",
                             "2", "--chunk", "1000", "--csv", str(table)], cwd=REPO, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while True:  # both workers integrating (beside them: multiprocessing's tracker)
            assert proc.poll() is None and time.monotonic() < deadline
            kids = _children(proc.pid)
            if sum(_cpu_seconds(k) > 1.0 for k in kids) >= 2:
                break
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130
    assert err == "formac: interrupted\n" and out == ""
    assert not table.exists()
    deadline = time.monotonic() + 30  # (multiprocessing's tracker ends when it sees its end)
    while any(_running(k) for k in kids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(_running(k) for k in kids)


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False

"""Sweeps of the rotor: the dispersion scene (``scenes/dispersion.toml``) and
``python -m rotor_example sweep``.

* the paper's case drawn by a sweep keeps the paper's K and H (Fig. 2);
* every draw of the scene is a rigid body with positive masses (the rotor's
  physics, :func:`rotor_example.params.physics`), over 10^4 samples;
* the rotor's command runs it with the rotor's physics among the checks of
  every draw: a normal without truncation that draws a negative mass is
  refused before any run, naming the field.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from formac.numeric.sweep import load_sweep

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def rotor():
    from rotor_example.model import load_model

    return load_model().model


def test_every_draw_of_the_dispersion_scene_is_a_rigid_body(rotor):
    from rotor_example.params import physics
    from rotor_example.scene import SCENES

    s = load_sweep(SCENES / "dispersion.toml")
    s.sweep.check(rotor, s.scene)
    n = 10000
    p0, y0 = rotor.params(), rotor.state()
    nominal = {v.key: (p0 if v.table == "parameters" else y0)[list(v.positions)]
               for v in s.sweep.varied}
    draws = s.sweep.draws(np.arange(n), nominal)
    labels = list(rotor.parameters)
    for i in range(n):
        values = dict(zip(labels, p0.tolist(), strict=True))
        for v in s.sweep.varied:
            if v.table == "parameters":
                values.update(zip(v.labels, draws[v.key][i].tolist(), strict=True))
        physics(values)  # raises for a refused draw
    assert abs(draws["MB"].mean() - 500.0) <= 4 * 10.0 / np.sqrt(n)


@pytest.mark.slow
def test_the_rotors_command_runs_its_dispersion_with_its_physics(tmp_path, capsys):
    from rotor_example.cli import main as rotor_main

    table = tmp_path / "d.csv"
    assert rotor_main(["sweep", "--samples", "2", "--csv", str(table)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("sweep dispersion: 2 trajectories, 2 succeeded, 0 failed\n")
    assert table.read_text().splitlines()[0].startswith("sample,MB,MR,BETA(1)")
    script = (REPO / "rotor_example" / "rotor.formac").as_posix()
    negative = tmp_path / "negative.toml"
    negative.write_text(f'[scene]\nmodel = "{script}"\nt_end = 1.0\n[sweep]\nsamples = 200\n'
                        '[sweep.parameters]\nMB = {distribution = "normal", std = 250}\n')
    assert rotor_main(["sweep", str(negative)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"{negative}:7:1: sample ")
    assert "which the model refuses: `MB` (mass of the body) must be positive" in line
    assert "truncate the distribution with `min`" in line


@pytest.mark.slow
def test_the_papers_case_drawn_by_a_sweep_has_the_papers_k_and_h(rotor):
    """Levinson (1977), Fig. 2: K = 86.4500 N m and |H| = 365.7642 kg m^2/s,
    conserved over the 100 s; the sweep's one value of MB is the paper's."""
    r = rotor.sweep(2, vary={"MB": {"distribution": "values", "values": [500.0]}},
                    collect={"final": ["KE", "HABS"], "drift": ["KE", "HABS"]}, rtol=1e-10)
    assert r.success.all() and (r["t"] == 100.0).all()
    assert np.abs(r["KE.final"] - 86.4500).max() <= 5e-5
    assert np.abs(r["HABS.final"] - 365.7642).max() <= 5e-5
    assert r["KE.drift"].max() <= 1e-9 and r["HABS.drift"].max() <= 1e-9

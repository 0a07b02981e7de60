"""General TOML scenes: every error of a file, each at its line and column.

Scenes here name hand-written model folders (``model = "pushed"``), so that no
derivation is needed; a scene naming a ``.formac`` script is derived through
formac.derivation instead.
"""

import math

import numpy as np
import pytest

from formac.numeric.scene import (
    INVALID,
    Checker,
    Field,
    Free,
    SceneError,
    load_scene,
    parse_scene,
    read_document,
)
from tests.numeric import folders

PUSH = """\
[scene]
name = "push"
description = "a mass pushed by a stepped force"
model = "pushed"
t_end = 3.0
output_step = 0.5

[parameters]
M = 2.0
F = {times = [0, 1, 2], values = [1.0, -2.0, 0.5], interpolation = "step", on = [[0.5, 2.5]]}

[initial]
U = 1.0

[outputs]
quantities = ["KE", "W"]
"""


_write = folders.write_text


def test_a_scene_runs_its_model(where):
    scene = load_scene(_write(where, PUSH))
    assert scene.name == "push" and scene.model == where / "pushed"
    r = scene.run()
    assert r.success and r.t.tolist() == [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    # work done by the force = change of kinetic energy, exactly
    assert np.abs(r.W - (r.KE - r.KE[0])).max() <= 1e-14
    # u: 1 until t = 1/2, + (1/2)/2 by t = 1, - 2/2 by t = 2, + (1/2)(1/2)/2 by 5/2
    assert r.U[-1] == pytest.approx(1 + 0.25 - 1.0 + 0.125, abs=1e-14)
    # along the way, by hand (M = 2, du/dt = F/2; F held at 1 on [1/2, 1), at -2
    # on [1, 2), at 1/2 on [2, 5/2), off after): 1, 1.25, 0.75, 0.25, 0.375, 0.375
    np.testing.assert_allclose(r.U[1:], [1.0, 1.25, 0.75, 0.25, 0.375, 0.375], rtol=0,
                               atol=1e-14)
    assert set(r.labels) == {"Q", "U", "W", "KE"}


def test_overrides_and_fixed_steps(where):
    text = PUSH.replace("[outputs]", '[integrator]\nmethod = "RK4"\nstep = 0.05\n\n[outputs]')
    scene = load_scene(_write(where, text))
    r = scene.run()
    assert r.method == "RK4" and r.success
    r = scene.run(method="DOP853", t_end=1.0)
    assert r.method == "DOP853" and r.t[-1] == 1.0


# (scene text, [(line, column, fragment)] of every error)
BAD = [
    ('[scene]\nmodel = 3\nt_end = -1\nbogus = 1\n[integrator]\nmethod = "EULER"\nrtol = 0\n'
     '[sceen]\n',
     [(2, 9, "`model` must be a string, got int 3"), (3, 9, "`t_end` must be positive"),
      (4, 1, "unknown key `bogus` in [scene]; allowed: name, description, model"),
      (6, 10, "`method` must be one of RK45, DOP853"), (7, 8, "`rtol` must be positive"),
      (8, 1, "unknown table [sceen]; allowed: scene, constants, parameters")]),
    ('[scene]\nt_end = 1.0\n', [(1, 1, "[scene] needs `model`")]),
    ('[scene]\nmodel = "m"\n[parameters]\nF = {times = [0, 1, 0.5], values = [1, 2, 3]}\n'
     'G = {value = 1, times = [0]}\nH = "x"\n',
     [(4, 21, "`times` must increase strictly"),
      (5, 1, "needs either `value` or `times` and `values`"),
      (6, 5, "`H` must be a number, got string 'x'")]),
    ('[scene]\nmodel = "m"\n[integrator]\nstep = 0.1\n[constants]\nN = 2.5\n',
     [(4, 8, "`step` is needed by, and only used by, the fixed-step methods"),
      (6, 5, "`N` must be an integer, got float 2.5")]),
    ('[scene]\nmodel = "m"\n[initial]\nU = [0, "x", 1]\n[outputs]\nquantities = ["A", 3]\n',
     [(4, 9, "`U` component 2 must be a number"),
      (6, 20, "an entry of `quantities` must be a string, got int 3")]),
    ('[scene]\nmodel = "m"\nt_end = = 3\n', [(3, 9, "Invalid value")]),
]


@pytest.mark.parametrize(("text", "errors"), BAD, ids=[b[1][0][2][:30] for b in BAD])
def test_every_error_of_a_file_is_reported_at_its_place(text, errors):
    with pytest.raises(SceneError) as err:
        parse_scene(text, "bad.toml")
    e = err.value
    lines = str(e).splitlines()
    assert len(lines) == len(errors) == len(e.errors), str(e)
    for line, (ln, col, fragment) in zip(lines, errors, strict=True):
        assert line.startswith(f"bad.toml:{ln}:{col}: ") and fragment in line, line
    assert (e.line, e.column) == errors[0][:2]


def test_errors_against_the_model_are_placed_too(where):
    text = (PUSH.replace("M = 2.0", "M = [2.0, 1]\nG = 3")
            .replace('"KE", "W"', '"KE", "XX"').replace("U = 1.0", "U = 1.0\nV = 2")
            .replace("[outputs]", '[constants]\nN = 4\n\n[outputs]'))
    scene = load_scene(_write(where, text))
    with pytest.raises(SceneError) as err:
        scene.run()
    lines = str(err.value).splitlines()
    path = where / "s.toml"
    assert lines == [
        f"{path}:9:5: `M` takes one number, got 2",
        f"{path}:10:1: unknown parameter `G`; the model pushed has M, F",
        f"{path}:15:1: unknown coordinate or speed `V`; the model pushed has Q, U",
        f"{path}:18:1: `N` is no PL/I variable of the script (it takes none)",
        f"{path}:21:21: unknown output 'XX' in `quantities`; the model pushed has KE, W "
        "(integrals) and cond",
    ]


def test_the_models_own_checks_are_placed_at_the_key(where):
    text = ('[scene]\nmodel = "rigid_body"\n[initial]\nW = [1, 0, 0]\nE = [0, 0, 0, 2]\n'
            '[integrator]\nmethod = "LieRK4"\nstep = 0.1\n')
    with pytest.raises(SceneError, match=r"s.toml:5:5: `E\(1\)`: the quaternion E\(1\), E\(2\), "
                       r"E\(3\), E\(4\) must have unit norm"):
        load_scene(_write(where, text)).run()
    text = '[scene]\nmodel = "pair"\n[integrator]\nmethod = "LieRK4"\nstep = 0.1\n'
    with pytest.raises(SceneError, match=r"s.toml:4:10: `method` 'LieRK4' moves quaternion "
                       "blocks; the model pair declares none"):
        load_scene(_write(where, text)).run()


def test_a_scene_that_cannot_be_read(tmp_path):
    with pytest.raises(SceneError, match="cannot read the scene"):
        load_scene(tmp_path / "missing.toml")
    (tmp_path / "latin.toml").write_bytes(b"[scene]\nname = \"\xe9\"\n")
    with pytest.raises(SceneError, match=r"latin.toml:2:1: the scene is not UTF-8 text"):
        load_scene(tmp_path / "latin.toml")


#: A client's own vocabulary, as data: one table of fields, one of subtables.
CLIENT = {
    "bodies": (Field("MB", "number", 500.0, positive=True),
               Field("BETA", "vector", (110.0, 100.0, 90.0), size=3)),
    "effects": Free("value"),
    "motor": (Field("mode", "choice", "constant", choices=("constant", "pd")),
              Field("on", "windows", None)),
}


def test_a_client_vocabulary_uses_the_same_checker():
    text = ('[bodies]\nMB = -1\nBETA = [1, 2]\nmass = 3\n[motor]\nmode = "p"\n'
            'on = [[2, 1]]\n[effects]\nc = 0.5\n')
    doc, checker = read_document(text, "rotor.toml")
    tables = checker.document(doc, CLIENT)
    assert tables["effects"] == {"c": 0.5} and tables["bodies"]["MB"] is INVALID
    with pytest.raises(SceneError) as err:
        checker.raise_errors()
    assert [(e.line, e.column) for e in err.value.errors] == [(2, 6), (3, 8), (4, 1), (6, 8),
                                                             (7, 7)]
    assert "a window of `on` must end after it starts" in str(err.value)
    ok_doc, ok = read_document('[bodies]\nMB = 3\n', "ok.toml")
    assert ok.document(ok_doc, CLIENT)["bodies"] == {"MB": 3.0, "BETA": (110.0, 100.0, 90.0)}
    ok.raise_errors()  # nothing to raise
    assert isinstance(Checker("x", None), Checker)


def test_math_of_the_oscillator_scene(where):
    text = ('[scene]\nmodel = "oscillator"\nt_end = 2.0\noutput_step = 0.25\n[parameters]\n'
            'K = 18.0\n[initial]\nQ = 0.5\n')
    r = load_scene(_write(where, text)).run()
    assert np.abs(r.Q - 0.5 * np.cos(3.0 * r.t)).max() <= 1e-8  # w = sqrt(18 / 2)
    assert r.drift["E"] <= 1e-9 and math.isclose(r.E[0], 18 * 0.25 / 2)

"""The work-precision engine measures what it claims (rotor_example.accuracy).

On the torque-free body, whose reference is the closed form: the engine's
error of RK4 falls as h^4 (slope 4 +- 0.3), DOP853's falls with its
tolerance, the implicit midpoint's energy drift is at rounding level, and
``accuracy_main`` writes a JSON with a winner per error level.
"""

import json
import math

import numpy as np
import pytest

from rotor_example import accuracy


@pytest.fixture(scope="module")
def rigid():
    (problem,) = accuracy.make_problems(["rigid"])
    return problem


def test_reference_is_the_closed_form(rigid):
    assert rigid.reference["reference_omega_error"] <= 1e-10


def test_rk4_error_falls_as_h4(rigid):
    steps = [0.1, 0.05, 0.025]
    pts = accuracy.run_problem(rigid, {"RK4": steps}, repeats=1)
    errors = [p.error for p in pts]
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(4.0, abs=0.3)
    assert [p.rhs_calls for p in pts] == [1 + 4 * round(100 / h) for h in steps]


def test_dop853_and_midpoint(rigid):
    pts = accuracy.run_problem(rigid, {"DOP853": [1e-6, 1e-9, 1e-12], "Midpoint": [0.1]},
                               repeats=1)
    dop = [p for p in pts if p.method == "DOP853"]
    assert dop[0].error > dop[1].error > dop[2].error
    assert dop[2].error <= 1e-9 and all(p.rhs_calls >= p.nfev > 0 for p in dop)
    (mid,) = [p for p in pts if p.method == "Midpoint"]
    assert mid.drift["K"] <= 1e-13 and mid.drift["H"] <= 1e-13
    assert mid.error > 1e-4  # second order: far less accurate than DOP853


def test_accuracy_main_writes_json_with_winners(tmp_path, capsys):
    out = tmp_path / "wp.json"
    code = accuracy.accuracy_main(["--problems", "rigid", "--methods", "DOP853,RK4", "--quick",
                                   "--quiet", "--json", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    entry = data["problems"]["rigid"]
    assert {p["method"] for p in entry["points"]} == {"DOP853", "RK4"}
    assert all(p["status"] == 0 and math.isfinite(p["error"]) for p in entry["points"])
    assert entry["winners"][0]["ranking"]  # someone reaches 1e-2
    text = capsys.readouterr().out
    assert "quickest method" in text and "DOP853" in text


def test_accuracy_main_rejects_bad_arguments(capsys):
    assert accuracy.accuracy_main(["--methods", "EULER"]) == 2
    assert "EULER" in capsys.readouterr().err
    assert accuracy.accuracy_main(["--problems", "nope"]) == 2
    assert accuracy.accuracy_main(["--repeats", "x"]) == 2

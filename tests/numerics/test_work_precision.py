"""The work-precision engine measures what it claims (rotor_example.accuracy).

On the torque-free body, whose reference is the closed form: the engine's
error of RK4 falls as h^4 (slope 4 +- 0.3), DOP853's falls with its
tolerance, the implicit midpoint's energy drift is at rounding level, and
``accuracy_main`` writes a JSON with a winner per error level.
"""

import json
import math

import pytest

from rotor_example import accuracy
from tests.numeric.test_precision import dop853_and_midpoint, rk4_error_falls_as_h4


@pytest.fixture(scope="module")
def rigid():
    (problem,) = accuracy.make_problems(["rigid"])
    return problem


def test_reference_is_the_closed_form(rigid):
    assert rigid.reference["reference_omega_error"] <= 1e-10


def test_rk4_error_falls_as_h4(rigid):
    rk4_error_falls_as_h4(rigid, 100.0)


def test_dop853_and_midpoint(rigid):
    mid = dop853_and_midpoint(rigid, 0.1, ("K", "H"))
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


@pytest.mark.slow
def test_quick_runs_three_methods_at_two_settings_over_20_s(tmp_path, capsys):
    out = tmp_path / "quick.json"
    assert accuracy.accuracy_main(["--quick", "--quiet", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    for name, t_end in (("rotor", 20.0), ("rigid", 20.0), ("long", 100.0)):
        entry = data["problems"][name]
        assert entry["t_end"] == t_end
        methods = [p["method"] for p in entry["points"]]
        assert set(methods) == set(accuracy.QUICK)
        if name != "long":  # the long run has one setting per method
            assert sorted(methods) == sorted(list(accuracy.QUICK) * 2)
    text = capsys.readouterr().out
    assert "nan" not in text


def test_a_failed_point_says_why_instead_of_nan(rigid):
    from formac.numeric.precision import Point, format_table

    ok = accuracy.run_problem(rigid, {"DOP853": [1e-6]}, repeats=1)[0]
    failed = Point("rigid", "RK4", 50.0, "step", math.nan, math.nan, 0.01, [0.01], 3, 3, {},
                   -4, "the step h = 50 is beyond the stability limit")
    text = format_table(rigid, [ok, failed])
    assert "nan" not in text
    row = text.splitlines()[-1]
    assert "failed" in row and "status -4 (" in row and "beyond the stability limit" in row
    assert failed.error_text().startswith("failed: status -4 (")
    assert ok.error_text() == f"error {ok.error:.2e}" and ok.status_text() == "ok"

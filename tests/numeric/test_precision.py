"""The work-precision engine measures what it claims, on models with closed forms."""

import json
import math

import numpy as np
import pytest

from formac.numeric import precision
from formac.numeric.files import write_atomic
from rotor_example import rigid_body
from tests.conftest import importable


@pytest.fixture(scope="module")
def body(system):
    return system("rigid_body")


@pytest.fixture(scope="module")
def problem(body):
    return precision.model_problem(body, t_end=20.0)


def test_reference_is_tight(problem, body):
    assert problem.reference["error_vs_rtol_1e-12"] <= 1e-9
    # the reference's body rates against the closed form
    r = precision.integrate(problem.rhs, (0.0, 20.0), problem.y0, "DOP853", rtol=1e-13,
                            atol=1e-15, t_eval=problem.t_eval, quaternions=body.quaternions)
    exact = rigid_body.closed_form((2.0, 1.0, 2.0 / 3.0), (math.cos(1.1), 0, math.sin(1.1)),
                                   r.t)
    assert np.abs(r.y[4:] - exact).max() <= 1e-10


def rk4_error_falls_as_h4(problem, t_end: float) -> None:
    """RK4's error falls as h^4 (slope 4 +- 0.3), at 4 right-hand sides a step."""
    steps = [0.1, 0.05, 0.025]
    pts = precision.run_problem(problem, {"RK4": steps}, repeats=1)
    slope = np.polyfit(np.log(steps), np.log([p.error for p in pts]), 1)[0]
    assert slope == pytest.approx(4.0, abs=0.3)
    assert [p.rhs_calls for p in pts] == [1 + 4 * round(t_end / h) for h in steps]


def dop853_and_midpoint(problem, midpoint_step: float, conserved) -> precision.Point:
    """DOP853's error falls with its tolerance (to 1e-9 at 1e-12); the implicit
    midpoint keeps the ``conserved`` quadratic invariants to rounding; returns
    the midpoint's point."""
    pts = precision.run_problem(
        problem, {"DOP853": [1e-6, 1e-9, 1e-12], "Midpoint": [midpoint_step]}, repeats=1)
    dop = [p for p in pts if p.method == "DOP853"]
    assert dop[0].error > dop[1].error > dop[2].error and dop[2].error <= 1e-9
    assert all(p.rhs_calls >= p.nfev > 0 for p in dop)
    (mid,) = [p for p in pts if p.method == "Midpoint"]
    assert all(mid.drift[name] <= 1e-13 for name in conserved)
    return mid


def test_rk4_error_falls_as_h4(problem):
    rk4_error_falls_as_h4(problem, 20.0)


def test_dop853_and_midpoint(problem):
    mid = dop853_and_midpoint(problem, 0.05, ("KE", "HABS"))
    assert mid.error > 1e-5 and mid.drift["quat_norm"] <= 1e-14


def test_an_output_error_and_a_drift_only_problem(body):
    p = precision.model_problem(body, "hn", t_end=5.0, error="HN(1)")
    (pt,) = precision.run_problem(p, {"LieRK4": [0.05]}, repeats=1)
    assert 0 < pt.error < 1e-5 and "HN(1)" in p.error_label
    long = precision.model_problem(body, "long", t_end=20.0, dt=5.0, reference=False)
    (pt,) = precision.run_problem(long, {"RK4": [0.1]}, repeats=1)
    assert math.isnan(pt.error) and pt.series["t"] == [0.0, 5.0, 10.0, 15.0, 20.0]
    assert pt.series["KE"][0] == 0.0 and max(pt.series["KE"]) > 0
    with pytest.raises(ValueError, match="`error`: 'X' is no output"):
        precision.model_problem(body, error="X")


def test_winners_tables_and_report(problem, tmp_path):
    lines = []
    results = precision.report([problem], {"DOP853": [1e-6, 1e-10], "RK4": [0.05]},
                               repeats=1, out=lines.append)
    entry = results["problems"]["rigid_body"]
    assert {p["method"] for p in entry["points"]} == {"DOP853", "RK4"}
    assert entry["winners"][0]["ranking"]  # someone reaches 1e-2
    text = "\n".join(lines)
    assert "quickest method" in text and "DOP853" in text and "rhs calls" in text
    write_atomic(tmp_path / "wp.json", json.dumps(results))
    assert json.loads((tmp_path / "wp.json").read_text())["problems"]


@pytest.mark.slow
def test_plots_are_written(problem, tmp_path):
    importable("matplotlib", "an optional extra: pip install -e '.[test]'")
    pts = precision.run_problem(problem, {"DOP853": [1e-6, 1e-8]}, repeats=1)
    (path,) = precision.plot_problem(problem, pts, tmp_path)
    assert path.read_bytes()[:4] == b"\x89PNG"

"""The one result: labels as keys and attributes, families, JSON and CSV."""

import json

import numpy as np
import pytest


@pytest.fixture(scope="module")
def run(system):
    return system("pair").simulate(t_end=1.0, output_step=0.5)


def test_labels_fields_and_families(run):
    assert run.labels == ("Q(1)", "Q(2)", "U(1)", "U(2)", "E")
    assert np.array_equal(run["U(1)"], run.y[2])
    assert run.U.shape == (2, 3) and np.array_equal(run.U[1], run["U(2)"])
    assert run.Q.shape == (2, 3) and run.E.shape == (3,)
    assert run.status == 0 and run.success and run.status_name == "success"
    assert run.t.tolist() == [0.0, 0.5, 1.0] and run.method == "DOP853"
    with pytest.raises(AttributeError, match=r"no field or label 'V'; its labels: Q\(1\.\.2\), U"):
        _ = run.V
    assert "U" in dir(run) and "E" in dir(run)


def test_json_and_csv(run):
    data = json.loads(run.json_text())
    assert list(data) == ["t", "Q(1)", "Q(2)", "U(1)", "U(2)", "E", "status", "message"]
    assert data["t"] == [0.0, 0.5, 1.0] and data["status"] == 0
    assert json.loads(run.json_text(["E", "U"])).keys() == {"t", "E", "U(1)", "U(2)", "status",
                                                            "message"}
    lines = run.csv_text(["Q(1)", "E"]).splitlines()
    assert lines[0] == "t,Q(1),E" and len(lines) == 4
    assert [float(x) for x in lines[1].split(",")] == [0.0, 0.5, run.E[0]]
    with pytest.raises(ValueError, match="`labels`: the result has no 'X'"):
        run.to_json(["X"])

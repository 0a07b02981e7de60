"""A model folder loaded: names, parameters, initial state, errors that name things."""

import json

import numpy as np
import pytest

from formac.numeric.model import Model, ModelFolderError, load_model
from formac.numeric.schedule import Schedule
from tests.numeric import folders


def test_attributes(system):
    body = system("rigid_body")
    assert body.coordinates == ("E(1)", "E(2)", "E(3)", "E(4)")
    assert body.speeds == ("W(1)", "W(2)", "W(3)") and body.integrals == ()
    assert body.outputs == ("KE", "HABS", "HN(1)", "HN(2)", "HN(3)", "NORM")
    assert body.parameters == {"I(1)": 2.0, "I(2)": 1.0, "I(3)": 2.0 / 3.0}
    assert body.quaternions == ((0, 1, 2, 3),) and body.spd and body.t_end == 100.0
    assert body.state_labels == body.coordinates + body.speeds
    assert body.initial["E(4)"] == 1.0 and body.initial["E(1)"] == 0.0
    assert system("pair").t_end == 10.0  # no t_end: the default


def test_params_by_label_family_or_vector(system):
    body = system("rigid_body")
    assert body.params({"I(2)": 3.0}).tolist() == [2.0, 3.0, 2.0 / 3.0]
    assert body.params({"I": [1, 2, 3]}).tolist() == [1.0, 2.0, 3.0]
    assert body.params([4, 5, 6]).tolist() == [4.0, 5.0, 6.0]


@pytest.mark.parametrize(("values", "fragment"), [
    ({"J": 1.0}, "unknown name 'J'; the model has I(1..3)"),
    ({"I(1)": float("nan")}, "`I(1)` must be a finite number"),
    ({"I(1)": "2"}, "`I(1)` must be a finite number"),
    ({"I": [1, 2]}, "`I` must have 3 numbers"),
    ({"I": [1, 2, float("inf")]}, "`I` must be finite"),
    ([1.0, 2.0], "`params` must be a dict of names, or 3 numbers"),
])
def test_bad_params_name_themselves_and_the_known_ones(system, values, fragment):
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        system("rigid_body").params(values)


def test_the_initial_state(system):
    body = system("rigid_body")
    y = body.state({"W": [0, 1, 0], "E": [0, 0, 0.6, 0.8]})
    assert y.tolist() == [0, 0, 0.6, 0.8, 0, 1, 0]
    with pytest.raises(ValueError, match="must have unit norm, its norm is 2"):
        body.state({"E(4)": 2.0})
    with pytest.raises(ValueError, match="unknown name 'U'"):
        body.state({"U": [1, 2, 3]})


def test_schedules_are_checked_against_the_parameters(system):
    body = system("rigid_body")
    assert body.schedules({"I": Schedule([1, 2, 3])})[0][0] == (0, 1, 2)
    with pytest.raises(ValueError, match="the schedule has 1 number"):
        body.schedules({"I": Schedule(1.0)})
    with pytest.raises(ValueError, match="unknown parameter 'K'"):
        body.schedules({"K": Schedule(1.0)})


def test_xy_and_outputs(system):
    body = system("rigid_body")
    X, Y = body.xy({"W": [1.0, 2.0, 3.0]})
    assert X.tolist() == np.diag([-2.0, -1.0, -2.0 / 3.0]).tolist()
    # Y = w x I w: (I3 - I2) w2 w3, (I1 - I3) w3 w1, (I2 - I1) w1 w2
    np.testing.assert_allclose(Y, [(2 / 3 - 1) * 6, (2 - 2 / 3) * 3, (1 - 2) * 2])
    y = np.stack([body.state({"W": [1.0, 0, 0]}), body.state({"W": [0, 1.0, 0]})], axis=1)
    out = body.outputs(0.0, y)  # the labels, called
    np.testing.assert_allclose(out["KE"], [1.0, 0.5])
    np.testing.assert_allclose(out["HABS"], [2.0, 1.0])


def test_checks_of_a_client_run_first(system, tmp_path):
    body = Model.load(folders.write(tmp_path / "b", "rigid_body"))

    def triangle(values):
        a, b, c = values["I(1)"], values["I(2)"], values["I(3)"]
        if a > b + c:
            raise ValueError(f"`I` = {(a, b, c)} is not the inertia of a rigid body")

    body.checks.append(triangle)
    with pytest.raises(ValueError, match="not the inertia of a rigid body"):
        body.params()
    with pytest.raises(ValueError, match="not the inertia"):
        body.simulate()


def test_bad_folders(tmp_path):
    with pytest.raises(ModelFolderError, match="no such file"):
        Model.load(tmp_path)
    folder = folders.write(tmp_path / "a", "oscillator")
    (folder / "model.json").write_text('{"name": "x",\n "speeds": [}')
    with pytest.raises(ModelFolderError, match=r"model.json:2:"):
        Model.load(folder)
    folder = folders.write(tmp_path / "b", "oscillator", outputs=["E"])
    with pytest.raises(ModelFolderError, match=r"outputs has shape \(2,\), the model's names "
                       r"need \(1,\)"):
        Model.load(folder)
    folder = folders.write(tmp_path / "c", "oscillator", conserved=["H"])
    with pytest.raises(ModelFolderError, match="the conserved H is no output"):
        Model.load(folder)
    folder = folders.write(tmp_path / "d", "oscillator", initial={"Z": 1})
    with pytest.raises(ModelFolderError, match="initial values of Z"):
        Model.load(folder)
    folder = folders.write(tmp_path / "f", "oscillator", locked=["V"])
    with pytest.raises(ModelFolderError, match="V is no speed of the model"):
        Model.load(folder)
    folder = folders.write(tmp_path / "g", "oscillator", quaternions=[["Q", "A", "B", "C"]])
    with pytest.raises(ModelFolderError, match="A is no coordinate of the model"):
        Model.load(folder)
    folder = folders.write(tmp_path / "e", "oscillator", outputs=["E", "t"])
    with pytest.raises(ModelFolderError, match="the names t are fields of a result"):
        Model.load(folder)


def test_load_model_reads_a_model_folder(tmp_path):
    folder = folders.write(tmp_path / "osc", "oscillator")
    model = load_model(folder)
    assert model.name == "oscillator" and json.loads((folder / "model.json").read_text())
    assert load_model(str(folder)).folder == folder


def test_formac_load_model_is_the_numeric_layers(tmp_path):
    import formac

    assert formac.load_model is load_model
    assert formac.load_model(folders.write(tmp_path / "osc", "oscillator")).name == "oscillator"
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        _ = formac.nothing

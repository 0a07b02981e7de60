"""The model folder (formac.derivation): its files, the cache and its key."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import formac
from formac import FormacEvalError, parse
from formac.derivation import cache_dir, derive_model, model_key
from formac.lang.interp import run_script
from tests.lang.spring import DAMPER as DAMPER_TEXT
from tests.lang.spring import SPRING_HEAD
from tests.printing.helpers import compiler

SPRING = SPRING_HEAD + """\
DEFINE(Q2 = Q**2);
OUTPUT(KE = M*U**2/2; PE = K*Q2/2);
CONSERVED(H = KE + PE);
INTEGRAL(WORK = -C*U**2);
INITIAL(Q = 1);
TIME(T, 5);
"""
DAMPER = ("damper.formac", DAMPER_TEXT)
PENDULUM = Path(__file__).resolve().parents[1] / "examples" / "double_pendulum.formac"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FORMAC_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_the_folder_holds_every_file(cache):
    folder = derive_model(SPRING, "spring.formac", effects=[DAMPER])
    assert folder.parent == cache and folder.name == model_key(SPRING, "spring.formac", [DAMPER])
    assert sorted(p.name for p in folder.iterdir()) == [
        "deck.f", "effects", "model.json", "model.py", "outputs.txt", "program.formac",
        "summary.json"]
    assert (folder / "program.formac").read_text() == SPRING
    assert (folder / "effects" / "damper.formac").read_text() == DAMPER[1]
    meta = json.loads((folder / "model.json").read_text())
    assert meta["name"] == "spring" and meta["source"] == "spring.formac"
    assert meta["coordinates"] == ["Q"] and meta["speeds"] == ["U"]
    assert meta["integrals"] == ["WORK"] and meta["effects"] == ["damper.formac"]
    assert meta["parameters"] == [["M", 2.0], ["K", 8.0], ["C", 0.1]]
    assert meta["outputs"] == ["KE", "PE", "H"] and meta["conserved"] == ["H"]
    assert meta["derive_seconds"] > 0


def test_outputs_txt_reads_back_to_the_model_terms(cache):
    folder = derive_model(SPRING, "spring.formac", effects=[DAMPER])
    spec = run_script(SPRING, "spring.formac", effects=[DAMPER]).model_spec()
    lines = dict(line.split(" = ", 1) for line in (folder / "outputs.txt").read_text().splitlines())
    # E = -K*Q - M*UD - C*U: X(1,1) = -M, Y(1) = K*Q + C*U
    assert parse(lines["X(1,1)"]) is parse("-M") and parse(lines["Y(1)"]) is parse("K*Q+C*U")
    assert parse(lines["RATE(Q)"]) is parse("U") and parse(lines["RATE(WORK)"]) is parse("-C*U**2")
    assert parse(lines["Q2"]) is parse("Q**2") and parse(lines["H"]) is parse("KE+PE")
    assert list(lines) == ["Q2", "X(1,1)", "Y(1)", "RATE(Q)", "RATE(WORK)", "KE", "PE", "H"]
    assert {k: parse(v) for k, v in lines.items()}["PE"] is dict(spec.outputs)[formac.sym("PE")]


def test_the_summary_counts_entries_terms_and_operations(cache):
    folder = derive_model(SPRING, "spring.formac", effects=[DAMPER])
    s = json.loads((folder / "summary.json").read_text())
    assert s["entries"] == {"X": 1, "Y": 1, "rates": 1, "integrals": 1, "defines": 1,
                            "intermediates": 0, "outputs": 3}
    assert s["terms"]["Y(1)"] == 2 and s["terms"]["X(1,1)"] == 1
    assert set(s["operations"]) == {"rhs", "outputs"}
    assert set(s["operations"]["rhs"]) == {"cse", "plain"}
    assert s["key"] == folder.name and s["formac_version"] == formac.__version__


def test_model_py_computes_the_spring(cache):
    folder = derive_model(SPRING, "spring.formac", effects=[DAMPER])
    ns: dict = {}
    exec((folder / "model.py").read_text(), ns)
    # y = (Q, U, WORK), p = (M, K, C)
    x, y, rates, integrands = ns["rhs"](0.0, [0.5, 2.0, 0.0], [2.0, 8.0, 0.1])
    assert x.tolist() == [[-2.0]] and y == [8.0 * 0.5 + 0.1 * 2.0]
    assert rates == [2.0] and integrands == [pytest.approx(-0.1 * 4.0)]
    ke, pe, h = ns["outputs"](0.0, [0.5, 2.0, 0.0], [2.0, 8.0, 0.1])
    assert (ke, pe) == (4.0, 1.0) and h == 5.0


def test_the_cache_is_used_and_its_key_changes_with_every_input(cache, monkeypatch):
    first = derive_model(SPRING, "spring.formac", effects=[DAMPER])
    stamp = (first / "model.json").stat().st_mtime_ns
    import formac.lang.interp as interp

    def no_run(*args, **kwargs):
        raise AssertionError("derived again")

    monkeypatch.setattr(interp, "run_script", no_run)
    assert derive_model(SPRING, "spring.formac", effects=[DAMPER]) == first
    assert (first / "model.json").stat().st_mtime_ns == stamp
    monkeypatch.undo()
    monkeypatch.setenv("FORMAC_CACHE", str(cache))
    keys = {model_key(SPRING, "spring.formac", [DAMPER]),
            model_key(SPRING + " ", "spring.formac", [DAMPER]),
            model_key(SPRING, "other.formac", [DAMPER]),
            model_key(SPRING, "spring.formac", [("other.formac", DAMPER[1])]),
            model_key(SPRING, "spring.formac", [(DAMPER[0], DAMPER[1] + " ")]),
            model_key(SPRING, "spring.formac", [DAMPER], {"K": 3}),
            model_key(SPRING, "spring.formac", [DAMPER], {"K": 4})}
    assert len(keys) == 7
    assert model_key("A", "s", (), {"A": 1, "B": 2}) == model_key("A", "s", (), {"B": 2, "A": 1})


def test_an_incomplete_folder_is_derived_again(cache):
    folder = derive_model(SPRING, "spring.formac", effects=[DAMPER])
    (folder / "model.json").unlink()
    (folder / "effects" / "stale.formac").write_text("OLD: EFFECT; END OLD;")
    assert derive_model(SPRING, "spring.formac", effects=[DAMPER]) == folder
    assert (folder / "model.json").is_file()
    assert [p.name for p in (folder / "effects").iterdir()] == ["damper.formac"]


def test_a_given_folder_and_use_cache_false(tmp_path, cache):
    folder = derive_model(SPRING, "spring.formac", effects=[DAMPER], folder=tmp_path / "out")
    assert folder == tmp_path / "out" and not cache.exists()
    stamp = (folder / "model.json").stat().st_mtime_ns
    derive_model(SPRING, "spring.formac", effects=[DAMPER], folder=folder, use_cache=False)
    assert (folder / "model.json").stat().st_mtime_ns != stamp


def test_errors_of_the_run_and_a_script_that_is_no_model(cache):
    with pytest.raises(FormacEvalError) as info:
        derive_model("LET(A = 1);", "a.formac")
    assert str(info.value).startswith("a.formac:1:1: the script declares no model")
    with pytest.raises(FormacEvalError) as info:
        derive_model(SPRING, "spring.formac")  # APPLY(FORCES) finds no part: C is unknown
    assert "uses C, which is no coordinate" in str(info.value)
    assert not cache.exists() or not any(cache.iterdir())


def test_where_the_cache_is(monkeypatch, tmp_path):
    monkeypatch.setenv("FORMAC_CACHE", str(tmp_path / "a"))
    assert cache_dir() == tmp_path / "a"
    monkeypatch.delenv("FORMAC_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert cache_dir() == tmp_path / "x" / "formac"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "formac"


def test_the_deck_compiles_and_agrees_with_model_py(tmp_path, cache):
    """gfortran compiles deck.f with a driver written for the double pendulum's
    subroutine; X, Y, RATE and E agree with model.py at a state."""
    gfortran = compiler("gfortran")
    folder = derive_model(PENDULUM.read_text(), PENDULUM.name)
    deck = (folder / "deck.f").read_text()
    assert "      SUBROUTINE DOUBLE_PENDULUM(G,L,M,TH,W,E,X,Y,RATE)\n" in deck
    state, params = [0.7, -1.1, 0.3, -0.8], {"M": [1.5, 0.75], "L": [1.25, 0.5], "G": 9.5}
    driver = f"""\
      PROGRAM DRIVER
      IMPLICIT NONE
      DOUBLE PRECISION G,L(2),M(2),TH(2),W(2),E,X(2,2),Y(2),RATE(2)
      INTEGER I
      G = {params['G']}D0
      L(1) = {params['L'][0]}D0
      L(2) = {params['L'][1]}D0
      M(1) = {params['M'][0]}D0
      M(2) = {params['M'][1]}D0
      TH(1) = {state[0]}D0
      TH(2) = {state[1]}D0
      W(1) = {state[2]}D0
      W(2) = {state[3]}D0
      CALL DOUBLE_PENDULUM(G,L,M,TH,W,E,X,Y,RATE)
      WRITE(*,'(ES26.17E3)') X(1,1),X(1,2),X(2,1),X(2,2),Y(1),Y(2)
      WRITE(*,'(ES26.17E3)') (RATE(I), I = 1, 2), E
      END
"""
    (tmp_path / "deck.f").write_text(deck)
    (tmp_path / "driver.f").write_text(driver)
    r = subprocess.run([gfortran, "-ffixed-form", "-std=f2008", "-Wall", "-o", "deck", "deck.f",
                        "driver.f"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0 and "Warning" not in r.stderr, r.stderr
    got = [float(v) for v in subprocess.run([str(tmp_path / "deck")], capture_output=True,
                                            text=True, check=True).stdout.split()]
    ns: dict = {}
    exec((folder / "model.py").read_text(), ns)
    p = [params["M"][0], params["M"][1], params["L"][0], params["L"][1], params["G"]]
    x, y, rates, _ = ns["rhs"](0.0, state, p)
    (e,) = ns["outputs"](0.0, state, p)
    np.testing.assert_allclose(got, [*x.ravel(), *y, *rates, e], rtol=1e-13, atol=1e-13)


def test_the_deck_names_the_time_apart_from_a_torque_of_the_same_name(cache):
    # the torque T(1) keeps its name; the time T, a scalar, becomes T_2
    text = SPRING_HEAD.replace("-K*Q - M*UD", "-K*Q - M*UD + T(1)") + \
        "PARAMETER(T(1) = 0);\nTIME(T);\nOUTPUT(CLOCK = T);\n"
    deck = (derive_model(text, "spring.formac", effects=[DAMPER]) / "deck.f").read_text()
    assert "      SUBROUTINE SPRING(C,K,M,Q,T,T_2,U,CLOCK,X,Y,RATE)\n" in deck
    assert "      CLOCK = T_2\n" in deck and "      DOUBLE PRECISION C,K,M,Q,T(1),T_2,U," in deck

"""The library of decks (``python -m rotor_example library``): its files are
the same bytes at every run, every FORTRAN deck compiles and agrees with the
numpy code, and every model keeps K and H when torque-free, simulated by
``formac simulate`` from the program the library wrote."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from io import StringIO

import numpy as np
import pytest

from formac import cli as formac_cli
from formac.lang.interp import run_script
from formac.numeric.result import relative_drift
from rotor_example import kane
from rotor_example.cli import main
from tests.printing.helpers import compiler

NAMES = sorted(kane.LIBRARY)
RTOL = 1e-10


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    out = tmp_path_factory.mktemp("library")
    assert main(["library", "-o", str(out)]) == 0
    return out


def _files(folder) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())
            if p.is_file() and p.name != "timings.json"}


@pytest.mark.slow
def test_the_index_lists_every_configuration_and_its_files(library):
    index = json.loads((library / "index.json").read_text())
    entries = {e["name"]: e for e in index["configurations"]}
    assert list(entries) == list(kane.LIBRARY)
    for name, e in entries.items():
        assert e["dof"] == kane.LIBRARY[name].speeds
        assert set(e["files"]) == {"program", "fortran", "c", "numpy"}
        for file in e["files"].values():
            assert (library / file).is_file()
        for kind in ("fortran", "c", "numpy rhs", "numpy outputs"):
            ops = e["operations"][kind]
            # CSE never computes more than the code without it
            assert 0 < ops["cse"]["operations"] <= ops["plain"]["operations"], (name, kind)
    text = (library / "index.md").read_text()
    assert all(f"| {name} | {kane.LIBRARY[name].speeds} |" in text for name in NAMES)
    timings = json.loads((library / "timings.json").read_text())
    assert set(timings) == set(NAMES) and all(t["derive_seconds"] > 0 for t in timings.values())


@pytest.mark.slow
def test_the_library_is_the_same_bytes_whatever_the_hash_seed(library, tmp_path):
    """A second run, in another process with another PYTHONHASHSEED."""
    env = dict(os.environ, PYTHONHASHSEED="12345")
    subprocess.run([sys.executable, "-m", "rotor_example", "library", "-o", str(tmp_path)],
                   check=True, capture_output=True, env=env)
    assert _files(tmp_path) == _files(library)


def test_only_writes_the_configurations_named(tmp_path, capsys):
    assert main(["library", "-o", str(tmp_path), "--only", "dual_spin"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "dual_spin.c", "dual_spin.f", "dual_spin.formac", "dual_spin.py", "index.json",
        "index.md", "timings.json"]
    assert "dual_spin: 7 dof" in capsys.readouterr().out


def test_an_unknown_name_or_an_unwritable_folder_is_one_line(tmp_path, capsys):
    assert main(["library", "-o", str(tmp_path), "--only", "nothing"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("no configuration 'nothing' in the library (known: paper_rotor,")
    assert list(tmp_path.iterdir()) == []
    blocked = tmp_path / "file"
    blocked.write_text("a file, not a folder\n")
    assert main(["library", "-o", str(blocked / "sub"), "--only", "dual_spin"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"cannot create the folder {blocked / 'sub'}: ") and \
        err.count("\n") == 1 and "Traceback" not in err
    if os.geteuid() != 0:  # root writes everywhere
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        try:
            assert main(["library", "-o", str(ro), "--only", "dual_spin"]) == 2
            assert capsys.readouterr().err.startswith(f"cannot write {ro / 'dual_spin.formac'}")
        finally:
            ro.chmod(0o755)


def _arguments(deck: str) -> tuple[str, list[str], dict]:
    """The subroutine's name, its arguments, and each argument's declaration
    (``X(8,8)``), read from the deck's cards."""
    statements, current = [], ""
    for card in deck.splitlines():
        if card.startswith("C"):
            continue
        if card[5:6] not in ("", " "):
            current += card[6:]
        else:
            statements.append(current)
            current = card[6:]
    statements.append(current)
    head = next(s for s in statements if s.startswith("SUBROUTINE "))
    name, args = re.fullmatch(r"SUBROUTINE (\w+)\((.*)\)", head).groups()
    declared = {}
    for s in statements:
        if s.startswith("DOUBLE PRECISION "):
            for entity in re.findall(r"\w+(?:\([\d,]+\))?", s[len("DOUBLE PRECISION "):]):
                declared[entity.split("(")[0]] = entity
    return name, args.split(","), declared


def _within(element: str, declared: dict) -> bool:
    """Whether the deck declares ``element`` (``L(2)``): its array, this big
    (a deck declares only the elements its statements read)."""
    name, _, idx = element.partition("(")
    if name not in declared:
        return False
    dims = declared[name].partition("(")[2].rstrip(")")
    sub = idx.rstrip(")")
    return (not dims and not sub) or (bool(dims) and all(
        int(i) <= int(d) for i, d in zip(sub.split(","), dims.split(","), strict=True)))


def _fortran(value: float) -> str:
    return f"{value!r}".replace("e", "D") if "e" in f"{value!r}" else f"{value!r}D0"


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_the_deck_compiles_and_agrees_with_the_numpy_code(library, tmp_path, name):
    """gfortran compiles NAME.f with a driver that sets the state and every
    parameter to random values; X, Y and the rates agree with NAME.py's rhs."""
    gfortran = compiler("gfortran")
    deck = (library / f"{name}.f").read_text()
    sub, args, declared = _arguments(deck)
    ns: dict = {}
    exec((library / f"{name}.py").read_text(), ns)
    spec = run_script((library / f"{name}.formac").read_text(), f"{name}.formac",
                      out=StringIO(), keep_outputs=False).model_spec()
    rng = np.random.default_rng(sum(map(ord, name)))
    y = rng.uniform(-1, 1, len(spec.state))
    p = rng.uniform(0.5, 1.5, len(spec.parameters))
    sets = [f"      {str(leaf).upper()} = {_fortran(float(v))}"
            for leaf, v in zip([*spec.state, *(q for q, _ in spec.parameters)], [*y, *p],
                               strict=True) if _within(str(leaf).upper(), declared)]
    assert {"U", "X", "Y", "RATE"} <= set(args) and len(sets) > len(spec.speeds)
    n, nr = len(spec.speeds), len(spec.coordinates) + len(spec.integrals)
    driver = "\n".join([
        "      PROGRAM DRIVER", "      IMPLICIT NONE",
        *(f"      DOUBLE PRECISION {declared[a]}" for a in args), "      INTEGER I, K",
        *(f"      {a} = 0D0" for a in args if "(" not in declared[a]),
        *sets,
        "      CALL " + sub + "(" + args[0] + ",",
        *(f"     C{a}," for a in args[1:-1]), f"     C{args[-1]})",
        f"      WRITE(*,'(ES26.17E3)') ((X(I,K), K = 1, {n}), I = 1, {n})",
        f"      WRITE(*,'(ES26.17E3)') (Y(I), I = 1, {n}), (RATE(I), I = 1, {nr})",
        "      END", ""])
    (tmp_path / "deck.f").write_text(deck)
    (tmp_path / "driver.f").write_text(driver)
    r = subprocess.run([gfortran, "-ffixed-form", "-std=f2008", "-Wall", "-Wno-unused-variable",
                        "-o", "deck", "deck.f", "driver.f"], cwd=tmp_path, capture_output=True,
                       text=True)
    assert r.returncode == 0 and "Warning" not in r.stderr, r.stderr
    got = [float(v) for v in subprocess.run([str(tmp_path / "deck")], capture_output=True,
                                            text=True, check=True).stdout.split()]
    x, yy, rates, _ = ns["rhs"](0.0, list(y), list(p))
    want = [*np.asarray(x).ravel(), *yy, *rates]
    assert len(got) == len(want) == n * n + n + nr
    scale = max(1.0, float(np.max(np.abs(want))))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * scale)


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_every_model_keeps_k_and_h_through_formac_simulate(library, tmp_path, name, capsys,
                                                            monkeypatch):
    """``formac simulate NAME.formac`` at rtol 1e-10, torque-free (the
    library's standard parameters), to the model's own end time (its TIME
    statement: 100 s for the gyrostats, 10 s for the booms): K and HABS
    change by at most 100 rtol relative, while the motion is not trivial
    (H(1), H(2), H(3) turn).

    Why 100 rtol: DOP853 keeps each step's local error below rtol relative to
    the state (atol 1e-12 is far below these states); K and HABS are smooth
    functions of the state, so each step moves them by about rtol relative,
    and over the few hundred steps of a run such errors add up to well under
    100 rtol unless the method drifts systematically, which is what the test
    is there to catch."""
    out = tmp_path / "run.json"
    monkeypatch.setenv("FORMAC_CACHE", str(tmp_path / "cache"))
    status = formac_cli.main(["simulate", str(library / f"{name}.formac"), "--rtol",
                              str(RTOL), "--json", str(out)])
    capsys.readouterr()
    assert status == 0
    run = json.loads(out.read_text())
    assert run["status"] == 0, run["message"]
    assert run["t"][-1] == kane.LIBRARY[name].t_end
    for quantity in ("KE", "HABS"):
        assert relative_drift(np.array(run[quantity])) <= 100 * RTOL, quantity
    h = np.array([run["H(1)"], run["H(2)"], run["H(3)"]])
    assert np.ptp(h, axis=1).max() > 1e-3 * np.abs(run["HABS"][0])

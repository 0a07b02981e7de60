"""The teaching examples in examples/: each script prints its expected output.

``NAME.out`` is what ``formac run NAME.formac`` prints.  The values in it
were worked out by hand (the expressions in :data:`HAND` below, written in
forms of our own, not copied from the program's output); the tests compare
them with the values the script computes (``--print linear``) and with the
2-D golden text read back by the independent reader of tests/lang/test_twod.
``broken_*.formac`` scripts fail on purpose: ``NAME.err`` is their message,
which the command line shows with the script's line and a caret.  The
example models (:data:`MODELS`) print nothing; their equations are checked
against ones worked by hand in tests/lang/test_examples_models.py, and here
that ``formac run`` ends them with the model's checks and no error.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import formac
from formac.cli import main
from tests.conftest import expected_report
from tests.lang.test_twod import _is_raised, read_2d

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# name -> the printed values, in order, as worked out by hand
HAND = {
    "paper_examples": [
        ("X1", "C*(A+B)**3"),
        # (A+B)**3 = A**3 + 3*A**2*B + 3*A*B**2 + B**3 (binomial theorem), times C
        ("X2", "C*A**3 + 3*C*A**2*B + 3*C*A*B**2 + C*B**3"),
        ("X3", "A**3 + 3*A**2*B + 3*A*B**2 + B**3"),
        ("X4", "Q.(T) + D*T*SIN(T)"),
        # d/dT: D*SIN(T) + D*T*COS(T) (product rule) + dQ/dT
        ("X5", "Q(1).(T) + D*SIN(T) + D*T*COS(T)"),
        ("X6", "QDOT + D*SIN(T) + D*T*COS(T)"),
        ("X7", "QDOT + ST*D + CT*D*T"),  # the paper prints X7 = QDOT + ST D + CT D T
        ("X7", None),  # ATOMIZEd: "X7 =", the paper's null string
    ],
    "binomial": [
        ("E", "(X+2*Y)**4"),
        # sum over k of C(4,k) X**(4-k) (2Y)**k: 1, 4*2, 6*4, 4*8, 16
        ("F", "X**4 + 8*X**3*Y + 24*X**2*Y**2 + 32*X*Y**3 + 16*Y**4"),
        ("C2", "24*Y**2"),
        ("C2E", "24*Y**2"),
        ("N", "4"),
        ("M", "0"),
        ("C0", "16*Y**4"),
        ("S", "81"),  # (1 + 2)**4
    ],
    "trig_identity": [
        ("E", "SIN(X)**2 + COS(X)**2"),
        ("R", "1"),  # 1 - COS**2 + COS**2
        ("O", "SIN(X)*COS(X)*(1 - COS(X)**2)"),  # SIN**3 = SIN * SIN**2
        ("P", "SIN(X)**4 + 2*SIN(X)**2*COS(X)**2 + COS(X)**4"),
        # (1-C**2)**2 + 2*(1-C**2)*C**2 + C**4 = 1 - 2C**2 + C**4 + 2C**2 - 2C**4 + C**4
        ("P1", "1"),
        ("W", "SIN(2*X)**2"),
    ],
    "pendulum_kane": [
        # r = L*(SIN(q), -COS(q)); v = dr/dt with dq/dt = U; a = dv/dt with dU/dt = UD
        ("VX", "L*U.(T)*COS(Q.(T))"),
        ("VY", "L*U.(T)*SIN(Q.(T))"),
        ("AX", "L*UD*COS(Q.(T)) - L*U.(T)**2*SIN(Q.(T))"),
        ("AY", "L*UD*SIN(Q.(T)) + L*U.(T)**2*COS(Q.(T))"),
        ("WX", "L*COS(Q.(T))"),
        ("WY", "L*SIN(Q.(T))"),
        ("FA", "-M*G*L*SIN(Q.(T))"),
        # -M*(L**2*UD*COS**2 - L**2*U**2*SIN*COS + L**2*UD*SIN**2 + L**2*U**2*SIN*COS)
        ("FI", "-M*L**2*UD*COS(Q.(T))**2 - M*L**2*UD*SIN(Q.(T))**2"),
        # m l**2 theta'' = -m g l sin(theta), written as FA + FI = 0
        ("KANE", "-M*L**2*UD - M*G*L*SIN(Q.(T))"),
        ("UDOT", "-G*SIN(Q.(T))/L"),
    ],
}

BROKEN = sorted(p.stem for p in EXAMPLES.glob("broken_*.formac"))

# the models, and the test module that checks what they derive
MODELS = ("double_pendulum", "pendulum_chain")
MODEL_TESTS = EXAMPLES.parent / "tests" / "lang" / "test_examples_models.py"


def _run(capsys, monkeypatch, *args: str) -> tuple[int, str, str]:
    monkeypatch.chdir(EXAMPLES)
    status = main(["run", *args])
    out, err = capsys.readouterr()
    return status, out, err


def _hand(name: str) -> list[tuple[str, formac.Term | None]]:
    return [(lhs, None if text is None else formac.parse(text)) for lhs, text in HAND[name]]


def test_every_example_is_checked():
    scripts = {p.stem for p in EXAMPLES.glob("*.formac")}
    assert scripts == set(HAND) | set(BROKEN) | set(MODELS)
    assert BROKEN
    for stem in MODELS:
        assert f'"{stem}.formac"' in MODEL_TESTS.read_text(), stem
    for stem in HAND:
        assert (EXAMPLES / f"{stem}.out").is_file(), stem
    for stem in BROKEN:
        assert (EXAMPLES / f"{stem}.err").is_file(), stem


@pytest.mark.parametrize("name", sorted(HAND))
def test_an_example_prints_its_expected_output(name, capsys, monkeypatch):
    assert _run(capsys, monkeypatch, f"{name}.formac") == (
        0, (EXAMPLES / f"{name}.out").read_text(), "")


@pytest.mark.parametrize("name", sorted(HAND))
def test_an_example_computes_the_values_worked_by_hand(name, capsys, monkeypatch):
    status, out, err = _run(capsys, monkeypatch, f"{name}.formac", "--print", "linear")
    assert (status, err) == (0, "")
    got = []
    for line in out.splitlines():
        lhs, _, rhs = line.partition(" =")
        got.append((lhs, formac.parse(rhs) if rhs.strip() else None))
    assert got == _hand(name)


def _values_2d(text: str) -> list[tuple[str, str]]:
    """(label, one-line text) of each value of a 2-D output: a main line,
    with the line of exponents above it if there is one."""
    lines = text.splitlines()
    out = []
    i = 0
    while i < len(lines):
        group = [lines[i]]
        if i + 1 < len(lines) and _is_raised(lines[i], lines[i + 1]):
            group.append(lines[i + 1])
        i += len(group)
        if group[-1].endswith(" ="):  # an ATOMIZEd name: no value
            out.append((group[-1][:-2], ""))
        else:
            out.append(read_2d(group))
    return out


@pytest.mark.parametrize("name", sorted(HAND))
def test_the_expected_output_reads_back_as_the_values_worked_by_hand(name):
    read = [(lhs, formac.parse(text) if text else None)
            for lhs, text in _values_2d((EXAMPLES / f"{name}.out").read_text())]
    assert read == _hand(name)


def test_the_pendulum_is_m_l2_theta2_equals_minus_m_g_l_sin_theta(capsys, monkeypatch):
    _, out, _ = _run(capsys, monkeypatch, "pendulum_kane.formac", "--print", "linear")
    v = {lhs: formac.parse(rhs) for lhs, rhs in (line.split(" = ") for line in out.splitlines())}
    # Kane's equation FA + FI = 0 is M*L**2*UD = -M*G*L*SIN(Q): their difference vanishes
    hand = formac.parse("M*L**2*UD") - formac.parse("-M*G*L*SIN(Q.(T))")
    assert formac.expand(v["KANE"] + hand) is formac.ZERO
    assert formac.expand(v["UDOT"] * formac.parse("L") + formac.parse("G*SIN(Q.(T))")) is \
        formac.ZERO


@pytest.mark.parametrize("name", BROKEN)
def test_a_broken_example_gives_its_message(name, capsys, monkeypatch):
    status, out, err = _run(capsys, monkeypatch, f"{name}.formac")
    assert (status, out) == (2, "")
    assert err == expected_report(EXAMPLES / f"{name}.formac")
    assert "Traceback" not in err


@pytest.mark.parametrize("name", MODELS)
def test_an_example_model_runs_through_the_models_checks(name, capsys, monkeypatch):
    assert _run(capsys, monkeypatch, f"{name}.formac") == (0, "", "")


def test_the_loop_variable_example_runs_once_j_is_imported(tmp_path, capsys, monkeypatch):
    # the fix examples/README.md gives: LET(J="J") as the loop's first statement
    text = (EXAMPLES / "broken_loop_variable.formac").read_text()
    fixed = text.replace('DO J = 1 TO 3;\n', 'DO J = 1 TO 3; LET(J="J");\n')
    assert fixed != text
    (tmp_path / "fixed.formac").write_text(fixed + "PRINT_OUT(A(1); A(2); A(3));\n")
    monkeypatch.chdir(tmp_path)
    assert main(["run", "fixed.formac", "--print", "linear"]) == 0
    assert capsys.readouterr().out == "A(1) = 1\nA(2) = 4\nA(3) = 9\n"

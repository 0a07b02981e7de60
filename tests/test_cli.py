"""The ``formac`` command line: run, check, repl; errors; atomic output files."""

from __future__ import annotations

import os
import subprocess
import sys
import types
from pathlib import Path

import pytest

import formac
from formac.cli import main
from tests.conftest import appendix_b_statements, expected_report, installed, paper_file

REPO = Path(__file__).resolve().parents[1]
INVALID = REPO / "tests" / "data" / "scripts" / "invalid"
VALID = REPO / "tests" / "data" / "scripts" / "valid"


def _python(*args, env_extra=None, input_text=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "formac", *args], capture_output=True,
                          text=True, env=env, cwd=REPO, input=input_text, timeout=120)


@pytest.fixture(scope="module")
def appendix_a():
    return str(paper_file("appendix_a.formac"))


def test_run_linear_prints_every_value_and_matches_appendix_b(appendix_a, capsys):
    assert main(["run", appendix_a, "--print", "linear"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    lines = out.splitlines()
    names = [line.split(" = ", 1)[0] for line in lines]
    assert names == ([f"E({j})" for j in range(1, 8)]
                     + [n for j in range(1, 8)
                        for n in [f"X({j},{k})" for k in range(1, 8)] + [f"Y({j})"]])
    values = {name: formac.parse(line.split(" = ", 1)[1]) for name, line in zip(names, lines,
                                                                                 strict=True)}
    for lhs, rhs in appendix_b_statements():
        assert values[lhs] is formac.parse(rhs), lhs


def test_python_dash_m_gives_the_same_values(appendix_a, capsys):
    assert main(["run", appendix_a, "--print", "linear"]) == 0
    in_process = capsys.readouterr().out.splitlines()
    proc = _python("run", appendix_a, "--print", "linear")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == len(in_process) == 63
    for a, b in zip(lines, in_process, strict=True):
        (la, ra), (lb, rb) = a.split(" = "), b.split(" = ")
        assert la == lb
        assert formac.parse(ra) is formac.parse(rb)
    proc = _python("run", appendix_a)
    assert proc.returncode == 0, proc.stderr
    assert "\nX(5,5) = -MB - MR\n" in proc.stdout


@pytest.mark.slow
def test_output_is_byte_identical_whatever_the_hash_seed(appendix_a):
    outs = []
    for seed in ("0", "1", "2", "5"):
        proc = _python("run", appendix_a, env_extra={"PYTHONHASHSEED": seed})
        assert proc.returncode == 0, proc.stderr
        outs.append(proc.stdout)
    assert len(set(outs)) == 1


def test_check_parses_only(appendix_a, capsys):
    assert main(["check", appendix_a]) == 0
    assert capsys.readouterr().out.endswith("ok, 1 top-level statement(s)\n")
    # a run-time error is not found by check
    assert main(["check", str(INVALID / "division_by_zero.formac")]) == 0


@pytest.mark.parametrize("path", sorted(INVALID.glob("*.formac")), ids=lambda p: p.stem)
def test_every_invalid_script_gives_its_located_message_and_status_2(path, capsys, monkeypatch):
    monkeypatch.chdir(INVALID)
    assert main(["run", path.name]) == 2
    err = capsys.readouterr().err
    assert err == expected_report(path)
    assert "Traceback" not in err


def test_syntax_errors_through_check(capsys, monkeypatch):
    monkeypatch.chdir(INVALID)
    assert main(["check", "do_without_end.formac"]) == 2
    assert capsys.readouterr().err == expected_report(INVALID / "do_without_end.formac")


def test_file_not_found(capsys, tmp_path):
    missing = tmp_path / "nofile.formac"
    assert main(["run", str(missing)]) == 2
    assert capsys.readouterr().err == f"{missing}:1:1: file not found\n"
    assert main(["check", str(missing)]) == 2


def test_subprocess_error_has_no_traceback_unless_debug():
    path = INVALID / "division_by_zero.formac"
    proc = _python("run", str(path))
    assert proc.returncode == 2
    assert proc.stderr.splitlines()[0] == f"{path}:2:10: division by zero"
    assert len(proc.stderr.splitlines()) == 3  # the message, the line, the caret
    for debug_first in (False, True):  # --debug before or after the command
        args = ["--debug", "run", str(path)] if debug_first else ["run", str(path), "--debug"]
        proc = _python(*args)
        assert proc.returncode == 2
        assert "Traceback" in proc.stderr
        assert proc.stderr.splitlines()[-3] == f"{path}:2:10: division by zero"


def test_internal_error_is_one_located_line(tmp_path, capsys, monkeypatch):
    from formac.lang.interp import Interpreter

    def boom(self, item):
        raise RuntimeError("boom")

    monkeypatch.setattr(Interpreter, "exec_let_item", boom)
    script = tmp_path / "s.formac"
    script.write_text("PUT SKIP;\n  LET(A = 1);\n")
    assert main(["run", str(script)]) == 2
    assert capsys.readouterr().err == f"{script}:2:3: internal error: RuntimeError: boom\n"


def _fake_fortran(monkeypatch):
    fake = types.ModuleType("formac.printing.fortran")
    fake.statement_cards = lambda lhs, rhs, double=False: [f"      {lhs}={formac.linear(rhs)}"]
    monkeypatch.setitem(sys.modules, "formac.printing.fortran", fake)


def test_punch_writes_the_deck(tmp_path, monkeypatch):
    _fake_fortran(monkeypatch)
    script = tmp_path / "p.formac"
    script.write_text("LET(X(1,1) = A*(B+C); Y(1) = 2); PUNCH_F(X(1,1)); PUNCH_F(Y(1));")
    deck = tmp_path / "deck.f"
    assert main(["run", str(script), "--punch", str(deck)]) == 0
    assert deck.read_text() == "      X(1,1)=A*(B+C)\n      Y(1)=2\n"


def _leftovers(folder: Path) -> list:
    return [p.name for p in folder.iterdir() if p.name.startswith(".formac-")]


def test_failed_run_keeps_the_earlier_deck_and_writes_what_was_printed(tmp_path, monkeypatch,
                                                                       capsys):
    _fake_fortran(monkeypatch)
    deck, out = tmp_path / "deck.f", tmp_path / "out.txt"
    deck.write_text("GOOD DECK\n")
    out.write_text("GOOD OUTPUT\n")
    script = tmp_path / "bad.formac"
    script.write_text("LET(X(1,1) = A); PUNCH_F(X(1,1)); PRINT_OUT(X(1,1));\nLET(B = 1/0);\n")
    assert main(["run", str(script), "--punch", str(deck), "--output", str(out)]) == 2
    assert capsys.readouterr().err == (
        f"{script}:2:10: division by zero\n"
        "    LET(B = 1/0);\n"
        "             ^\n"
        f"{out}: the output printed before the script stopped at {script}:2:10\n")
    assert deck.read_text() == "GOOD DECK\n"  # a deck is written only by a whole run
    assert out.read_text() == "X(1,1) = A\n"  # what was printed before the error
    assert _leftovers(tmp_path) == []
    # a script that does not parse runs nothing and writes nothing
    out.write_text("GOOD OUTPUT\n")
    script.write_text("PRINT_OUT(A);\nLET(B = );\n")
    assert main(["run", str(script), "-o", str(out)]) == 2
    assert capsys.readouterr().err.startswith(f"{script}:2:9: expected an expression")
    assert out.read_text() == "GOOD OUTPUT\n"
    script.write_text("LET(X(1,1) = A); PUNCH_F(X(1,1)); PRINT_OUT(X(1,1));\n")
    assert main(["run", str(script), "--punch", str(deck), "-o", str(out), "--print",
                 "linear"]) == 0
    assert deck.read_text() == "      X(1,1)=A\n"
    assert out.read_text() == "X(1,1) = A\n"
    assert capsys.readouterr().out == ""
    assert _leftovers(tmp_path) == []


def test_unwritable_output_is_one_line(tmp_path, capsys):
    script = tmp_path / "p.formac"
    script.write_text("LET(A = 1); PRINT_OUT(A);")
    target = tmp_path / "no" / "such" / "out.txt"
    assert main(["run", str(script), "-o", str(target)]) == 2
    assert capsys.readouterr().err == (f"{script}:1:1: cannot write {target}: "
                                       "No such file or directory\n")


def test_punch_without_the_fortran_printer_is_an_error(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "formac.printing.fortran", None)  # import fails
    deck = tmp_path / "deck.f"
    deck.write_text("GOOD DECK\n")
    script = tmp_path / "p.formac"
    script.write_text("LET(X(1,1) = A); PUNCH_F(X(1,1));")
    assert main(["run", str(script), "--punch", str(deck)]) == 2
    assert "formac.printing.fortran) is not available" in capsys.readouterr().err
    assert deck.read_text() == "GOOD DECK\n"


def test_width_option(appendix_a, capsys):
    assert main(["run", appendix_a, "--width", "50"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) <= 50
    assert len(lines) > 63 * 2


def test_bad_width_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", "x.formac", "--width", "5"])
    assert info.value.code == 2


def test_trace(appendix_a, capsys):
    assert main(["run", appendix_a, "--trace", "--print", "linear", "--width", "100"]) == 0
    out = capsys.readouterr().out
    # each LET item's text (line 23 of the script), then its value
    assert out.startswith("appendix_a.formac:23: P1(1)=2\nP1(1) = 2\n"
                          "appendix_a.formac:23: P1(2)=3\nP1(2) = 3\n")
    # DO passes (the import LET(J="J") adds nothing to them) and DIFF rules
    assert ("appendix_a.formac:29: DO J = 4\n"
            "appendix_a.formac:30: DIFF(U(4)) = CHAIN(UD(4))\n"
            "appendix_a.formac:29: DO J = 5\n") in out
    # a statement over two lines, its blanks squeezed, then the value of each pass
    assert ("appendix_a.formac:40: DO J = 2\n"
            "appendix_a.formac:41: ALR(J)=DERIV(OR(J),T)+OB(P1(J))*OR(P2(J)) "
            "-OB(P2(J))*OR(P1(J))\n"
            "ALR(2) = UD(2)-U(1)(0).(T)*U(3)(0).(T)+U(3)(0).(T)*(U(1)(0).(T)+U(4)(0).(T))\n"
            ) in out
    assert "appendix_a.formac:100: ATOMIZE ALR(1)\n" in out
    assert "appendix_a.formac:116: SAVE E(1)\n" in out
    # X(1,1) is assigned three times (lines 125-127), printed, then punched (which
    # the trace shows): the last value assigned is the one printed and punched,
    # and the one on Appendix B's deck
    values = [line for line in out.splitlines() if line.startswith("X(1,1) = ")]
    assert len(values) == 5 and values[2] == values[3] == values[4]
    assert "appendix_a.formac:129: PUNCH_F X(J,K)\n" + values[4] + "\n" in out
    assert formac.parse(values[4].split(" = ")[1]) is formac.parse(
        dict(appendix_b_statements())["X(1,1)"])


def test_trace_in_2d_keeps_to_the_width(appendix_a, capsys):
    assert main(["run", appendix_a, "--trace", "--width", "40"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) <= 40
    at = lines.index("appendix_a.formac:41: ALR(J)=")  # the text, wrapped after operators
    assert lines[at:at + 4] == ["appendix_a.formac:41: ALR(J)=",
                                "    DERIV(OR(J),T)+OB(P1(J))*OR(P2(J)) -",
                                "    OB(P2(J))*OR(P1(J))",
                                "ALR(1) = UD(1) + UD(4)"]


def test_max_steps(appendix_a, capsys):
    assert main(["run", appendix_a, "--max-steps", "100"]) == 2
    assert "the script ran more than 100 steps" in capsys.readouterr().err


def test_repl_subprocess():
    proc = _python("repl", "--print", "linear",
                   input_text="LET(A = (X+1)**2);\nEXPAND(A);\nLET(B = 1/0);\nquit\n")
    assert proc.returncode == 2  # piped input with an error
    assert proc.stdout == "A = (1+X)**2\n1+2*X+X**2\n"
    assert proc.stderr == "<repl>:3:10: division by zero\n    LET(B = 1/0);\n             ^\n"
    proc = _python("repl", input_text="LET(A = 1);\nPUNCH_F(A);\n")
    assert proc.returncode == 0
    assert proc.stdout == "A = 1\n      A = 1\n"  # the PUNCH_F card is shown


def test_console_script():
    formac_script = installed("formac", "pip install -e . puts the console script on PATH")
    proc = subprocess.run([formac_script, "run", str(VALID / "paper_examples.formac"), "--print",
                           "linear"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0
    assert proc.stdout == (VALID / "paper_examples.linear").read_text()


@pytest.mark.slow
def test_emit_writes_a_routine_for_the_punched_values(tmp_path):
    import subprocess as sp
    import sys as _sys

    script = tmp_path / "s.formac"
    script.write_text("LET(Z = (A+B)**2*C); PUNCH_F(Z);")
    out = tmp_path / "z.py"
    r = sp.run([_sys.executable, "-m", "formac", "emit", str(script), "--lang", "numpy",
                "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    ns: dict = {}
    exec(out.read_text(), ns)
    # (2+3)**2 * 7 = 175, by the routine named after the script
    assert ns["s"](2.0, 3.0, 7.0) == (175.0,)
    r = sp.run([_sys.executable, "-m", "formac", "emit", str(script), "--lang", "cobol"],
               capture_output=True, text=True)
    assert r.returncode == 2
    empty = tmp_path / "e.formac"
    empty.write_text("LET(Z = A);")
    r = sp.run([_sys.executable, "-m", "formac", "emit", str(empty), "--lang", "c"],
               capture_output=True, text=True)
    assert r.returncode == 2 and "e.formac:1:1: the script punches nothing" in r.stderr


def test_the_command_line_writes_through_the_one_atomic_writer():
    """Its text, bytes, permissions and failures: tests/numeric/test_files.py."""
    from formac.cli import write_atomically
    from formac.numeric.files import write_atomic

    assert write_atomically is write_atomic


def test_a_model_error_of_the_end_of_the_run_fails_run_and_emit(tmp_path, capsys):
    # the checks run after the last statement: nothing is punched or emitted
    script = tmp_path / "m.formac"
    script.write_text("COORDINATE(TH = W); SPEED(W);\nDYNAMICS(X, Y);\n"
                      "LET(X(1,1) = -1; Y(1) = -K*SIN(TH)); PUNCH_F(Y(1));\n")
    message = (f"{script}:2:1: Y(1) uses K, which is no coordinate, speed, parameter or "
               "definition\n    DYNAMICS(X, Y);\n    ^\n")
    deck, routine = tmp_path / "m.f", tmp_path / "m.c"
    assert main(["run", str(script), "--punch", str(deck)]) == 2
    assert capsys.readouterr().err == message
    assert main(["emit", str(script), "--lang", "c", "-o", str(routine)]) == 2
    assert capsys.readouterr().err == message
    assert not deck.exists() and not routine.exists()
    # --output gets what was printed, and says the run ended before the checks failed
    out = tmp_path / "m.txt"
    script.write_text(script.read_text() + "PRINT_OUT(Y(1));\n")
    assert main(["run", str(script), "--print", "linear", "-o", str(out)]) == 2
    assert capsys.readouterr().err == message + (
        f"{out}: the output printed before the script ended, and the model's checks failed, "
        f"at {script}:2:1\n")
    assert out.read_text() == "Y(1) = -K*SIN(TH)\n"
    # declared, K is a parameter and both commands succeed
    script.write_text("PARAMETER(K = 2);\n" + script.read_text())
    assert main(["emit", str(script), "--lang", "c", "-o", str(routine)]) == 0
    assert "    Y[0] = -K*sin(TH);\n" in routine.read_text()


@pytest.mark.slow
def test_version(capsys):
    for args in (["--version"],):
        with pytest.raises(SystemExit) as info:
            main(args)
        assert info.value.code == 0
        assert capsys.readouterr().out == f"formac {formac.__version__}\n"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.run([sys.executable, "-m", "rotor_example", "--version"], cwd=REPO,
                          env=env, capture_output=True, text=True, timeout=120)
    assert (proc.returncode, proc.stdout) == (0, f"rotor_example {formac.__version__}\n")


def test_emit_help_describes_every_language(capsys):
    from formac.printing.emit import LANGUAGES

    with pytest.raises(SystemExit):
        main(["emit", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for key, lang in LANGUAGES.items():
        assert f"{key}: {' '.join(lang.description.split())}" in text
    assert "single precision" in text and "DOUBLE PRECISION" in text


def test_emit_names_the_routine_after_the_script(tmp_path, capsys):
    script = tmp_path / "two-body.formac"
    script.write_text("LET(Z = A*B); PUNCH_F(Z);")
    assert main(["emit", str(script), "--lang", "f77"]) == 0
    assert "      SUBROUTINE TWO_BODY(A,B,Z)\n" in capsys.readouterr().out
    assert main(["emit", str(script), "--lang", "c", "--name", "f"]) == 0
    assert "void f(double A, double B, double *Z)" in capsys.readouterr().out
    # a routine named like one of its variables is refused, with the way out
    clash = tmp_path / "z.formac"
    clash.write_text("LET(Z = A*B); PUNCH_F(Z);")
    assert main(["emit", str(clash), "--lang", "f77"]) == 2
    assert "'Z' (the subroutine name) is also the name of one of its variables" in \
        capsys.readouterr().err
    assert main(["emit", str(clash), "--lang", "f77", "--name", "ZZ"]) == 0


def test_emit_latex_is_a_document_of_the_punched_values(tmp_path, capsys):
    from tests.printing.latex_reader import read_blocks
    from tests.printing.test_latex import check_structure

    script = tmp_path / "demo_1.formac"
    script.write_text("LET(X(1,2) = (A+B)**2/3; Y = Q(1).(T)*SIN(Q.(T)));\n"
                      "PUNCH_F(X(1,2)); PUNCH_F(Y);\n")
    assert main(["emit", str(script), "--lang", "latex"]) == 0
    text = capsys.readouterr().out
    check_structure(text)
    assert "\\section*{demo\\_1}" in text
    assert read_blocks(text) == [(formac.parse("X(1,2)"), formac.parse("(A+B)**2/3")),
                                 (formac.parse("Y"), formac.parse("Q(1).(T)*SIN(Q.(T))"))]


def test_run_print_latex(tmp_path, capsys):
    from tests.printing.latex_reader import read_blocks

    script = tmp_path / "s.formac"
    script.write_text("LET(E = EXPAND((A+B)**6)); PRINT_OUT(E); PUT SKIP(3); ATOMIZE(E);\n"
                      "PRINT_OUT(E);\n")
    assert main(["run", str(script), "--print", "latex", "--width", "30"]) == 0
    out = capsys.readouterr().out
    assert read_blocks(out) == [(formac.parse("E"), formac.expand(formac.parse("(A+B)**6"))),
                                (formac.parse("E"), None)]
    assert out.count("\\\\\n") >= 1  # broken to the width


def _cpu_seconds(pid: int) -> float:
    """User time used so far by the process ``pid`` (Linux's /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) / os.sysconf("SC_CLK_TCK")


def _interrupted(args, input_text=None, first_line=True):
    """Run ``formac ARGS`` in a process, wait until it is running the script
    (its first line of output, or else 1.5 s of CPU time: far more than
    starting takes), send it Ctrl-C (SIGINT); return its exit status, stdout
    and stderr."""
    import signal
    import time

    env = dict(os.environ, PYTHONPATH=str(REPO), PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "formac", *args], cwd=REPO, env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        if input_text is not None:
            proc.stdin.write(input_text)
            proc.stdin.flush()
        first = ""
        if first_line:
            first = proc.stdout.readline()
        else:
            deadline = time.monotonic() + 120
            while _cpu_seconds(proc.pid) < 1.5:
                assert time.monotonic() < deadline and proc.poll() is None
                time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, first + out, err


LONG_LOOP = 'DO J = 1 TO 100000000; LET(J="J"); LET(A = J*X); END;'


@pytest.mark.slow
def test_ctrl_c_stops_a_run_without_a_traceback(tmp_path):
    script = tmp_path / "long.formac"
    script.write_text("LET(B = 1); PRINT_OUT(B);\n" + LONG_LOOP + "\n")
    out = tmp_path / "out.txt"
    status, stdout, stderr = _interrupted(["run", str(script), "--print", "linear"])
    assert status == 130
    assert stdout == "B = 1\n"
    assert stderr == f"{script}: interrupted\n"
    # with -o, the file gets what was printed, and the message says so
    script.write_text(f"LET(B = 1); PRINT_OUT(B);\nLET(M = 1); PUNCH_F(M);\n{LONG_LOOP}\n")
    deck = tmp_path / "deck.f"
    status, _, stderr = _interrupted(["run", str(script), "--print", "linear", "-o", str(out),
                                      "--punch", str(deck)], first_line=False)
    assert status == 130 and "Traceback" not in stderr
    assert stderr == (f"{script}: interrupted\n"
                      f"{out}: the output printed before the script was interrupted\n")
    assert out.read_text() == "B = 1\n"
    assert not deck.exists()  # the deck is written only by a whole run


def test_ctrl_c_in_the_repl_without_a_traceback():
    status, stdout, stderr = _interrupted(["repl"], "LET(B = 1);\n" + LONG_LOOP + "\n")
    assert status == 130  # piped input: Ctrl-C ends the session
    assert stdout == "B = 1\n"
    assert "Traceback" not in stderr and "interrupted" in stderr

"""The interactive loop (formac.lang.repl), driven with in-memory streams."""

from __future__ import annotations

import io

import formac
from formac.lang.interp import Interpreter
from formac.lang.repl import HELP, needs_more, repl


def _session(text: str, printer: str = "linear", status: int = 0
             ) -> tuple[str, str, Interpreter]:
    """Run ``text`` through the REPL as piped input; its exit status must be
    ``status`` (2 when a statement fails)."""
    out, err = io.StringIO(), io.StringIO()
    it = Interpreter(printer=printer, out=out, echo=True, show_cards=True)
    assert repl(it, io.StringIO(text), out, err) == status
    return out.getvalue(), err.getvalue(), it


class _Terminal:
    """A terminal's input: lines typed one by one, ``None`` standing for Ctrl-C."""

    def __init__(self, lines) -> None:
        self.lines = list(lines)

    def isatty(self) -> bool:
        return True

    def readline(self) -> str:
        if not self.lines:
            return ""
        line = self.lines.pop(0)
        if line is None:
            raise KeyboardInterrupt
        return line + "\n"


def _typed(lines, interp=None) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    it = interp or Interpreter(printer="linear", out=out, echo=True, show_cards=True)
    it.out = out
    status = repl(it, _Terminal(lines), out, err)
    return status, out.getvalue(), err.getvalue()


def test_let_shows_values_and_expressions_are_printed():
    out, err, _ = _session("LET(A = (X+1)**2; B = EXPAND(A));\nCOEFF(B, X);\n")
    assert out == "A = (1+X)**2\nB = 1+2*X+X**2\n2\n"
    assert err == ""


def test_a_statement_may_span_lines():
    out, _, _ = _session("LET(B = EXPAND((X+1)**2)\n   + 1);\n")
    assert out == "B = 2+2*X+X**2\n"


def test_do_loop_runs_when_its_end_arrives():
    out, _, it = _session('DO J = 1 TO 3; LET(J="J");\n  LET(S(J) = J**2);\nEND;\nS(3);\n')
    assert out.splitlines()[-1] == "9"
    assert it.bindings[formac.sym("S", (2,))] is formac.num(4)


def test_procedure_defined_then_called_later():
    text = ("F_FUNCTION(SQ);\nSQ: F_PROCEDURE(X);\n  F_RETURN(X*X);\nF_END SQ;\n"
            "SQ(A+1);\n")
    out, err, _ = _session(text)
    assert out == "(1+A)**2\n"
    assert err == ""


def test_errors_name_the_session_line_and_the_session_goes_on():
    out, err, _ = _session("LET(A = 1);\n\nLET(B = A/(A-1));\nLET(C = 2);\nFOO(X) + ;\n",
                           status=2)
    assert err.splitlines() == [
        "<repl>:3:10: division by zero",
        "    LET(B = A/(A-1));",
        "             ^",
        "<repl>:5:10: expected an expression, found ';'",
        "    FOO(X) + ;",
        "             ^",
    ]
    assert out == "A = 1\nC = 2\n"


def test_error_inside_a_procedure_defined_earlier_points_into_its_body():
    text = ("F_FUNCTION(F);\nF: F_PROCEDURE(S);\n  F_RETURN(1/(S-S));\nF_END F;\n"
            "LET(A = 1);\nF(A);\n")
    _, err, _ = _session(text, status=2)
    assert err == ("<repl>:3:13: division by zero\n"
                   "      F_RETURN(1/(S-S));\n"
                   "                ^\n"
                   "<repl>:6:1: in the call of F\n"
                   "    F(A);\n"
                   "    ^\n")


def test_quit_and_end_of_input_leave():
    out, _, _ = _session("LET(A = 1);\nquit\nLET(B = 2);\n")
    assert out == "A = 1\n"
    out, err, _ = _session("LET(A = 1);\nLET(B = \n", status=2)
    assert out == "A = 1\n"
    assert err == "<repl>:2:1: the input ended inside an unfinished statement\n"


def test_2d_printing_in_the_repl():
    out, _, _ = _session("LET(X2 = EXPAND(C*(A+B)**2));\n", printer="2d")
    assert out == "               2      2\nX2 = 2A B C + A  C + B  C\n"


def test_needs_more():
    assert needs_more("LET(A = 1")
    assert needs_more("/* a comment")
    assert needs_more("DO J=1 TO 2; LET(A=J);")
    assert needs_more("P: F_PROCEDURE(S); F_RETURN(S);")
    assert not needs_more("P: F_PROCEDURE(S); F_RETURN(S); F_END P;")
    assert not needs_more("LET(A = 1);")
    assert not needs_more("LET(A = 1)) ;")  # complete, if wrong: the parser reports it
    assert not needs_more("LET(DO = 1);")  # DO as a name does not open a block


def test_quit_inside_an_unfinished_statement_leaves():
    for word in ("quit", "exit", "exit()", "quit();", "EXIT"):
        out, err, it = _session(f"LET(A = 1);\nLET(B = A\n{word}\nLET(C = 2);\n")
        assert (out, err) == ("A = 1\n", "")
        assert formac.sym("B") not in it.bindings


def test_help_describes_the_session():
    out, err, _ = _session("help\nLET(A = 1);\nHELP;\n")
    assert out == HELP + "A = 1\n" + HELP
    assert err == ""
    for words in ("quit, exit", "Ctrl-C", "PUNCH_F", "upper case"):
        assert words in HELP
    # line numbers still count the help lines
    _, err, _ = _session("help\nLET(A = 1/0);\n", status=2)
    assert err.startswith("<repl>:2:10: division by zero\n")


def test_punch_f_shows_its_cards():
    out, err, it = _session("LET(X(1,2) = A*(B+C));\nPUNCH_F(X(1,2));\n")
    assert (out, err) == ("X(1,2) = A*(B+C)\n      X(1,2) = A*(B+C)\n", "")
    assert it.punched == [("X(1,2)", formac.parse("A*(B+C)"))]


def test_a_loop_does_not_echo_the_import_of_its_variable():
    out, _, _ = _session('DO J = 1 TO 3; LET(J="J");\n  LET(S(J) = J**2);\nEND;\n')
    assert out == "S(1) = 1\nS(2) = 4\nS(3) = 9\n"
    # nor the LETs inside a procedure it calls
    out, _, _ = _session("F_FUNCTION(G);\nG: F_PROCEDURE(S);\n  LET(S = S+1);\n  F_RETURN(S);\n"
                         "F_END G;\nLET(A = G(X));\n")
    assert out == "A = 1+X\n"


def test_piped_input_with_an_error_exits_2():
    _session("LET(A = 1);\n", status=0)
    _session("LET(A = 1/0);\nLET(B = 1);\n", status=2)
    _session("FOO BAR;\n", status=2)


def test_ctrl_c_drops_the_unfinished_statement_then_leaves_at_an_empty_prompt():
    status, out, err = _typed(["LET(A = 1);", "LET(B = A", None, "LET(C = A+1);", None,
                               "LET(D = 4);"])
    assert status == 0
    assert "A = 1\n" in out and "C = 2\n" in out and "D = 4" not in out
    assert "B = " not in out
    assert err == "(the unfinished statement is dropped)\n"
    assert "Traceback" not in out + err
    # a prompt was shown for each line read
    assert out.count("FORMAC> ") == 4 and out.count("    ... ") == 1


def test_ctrl_c_stops_a_running_statement_and_the_session_goes_on(monkeypatch):
    real = Interpreter.exec_let_item

    def slow(self, item):
        if item.target.name == "SLOW":
            raise KeyboardInterrupt
        return real(self, item)

    monkeypatch.setattr(Interpreter, "exec_let_item", slow)
    status, out, err = _typed(["LET(A = 1; SLOW = 2);", "LET(B = A+1);", "quit"])
    assert status == 0
    assert "A = 1\n" in out and "B = 2\n" in out and "SLOW" not in out
    assert err == ("<repl>: interrupted: the statement stopped (what it assigned before "
                   "stays)\n")
    # piped input: Ctrl-C ends the session with status 130
    out, err = io.StringIO(), io.StringIO()
    it = Interpreter(printer="linear", out=out, echo=True)
    assert repl(it, io.StringIO("LET(SLOW = 1);\nLET(B = 2);\n"), out, err) == 130
    assert out.getvalue() == ""

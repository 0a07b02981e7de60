"""The interactive loop (formac.lang.repl), driven with in-memory streams."""

from __future__ import annotations

import io

import formac
from formac.lang.interp import Interpreter
from formac.lang.repl import needs_more, repl


def _session(text: str, printer: str = "linear") -> tuple[str, str, Interpreter]:
    out, err = io.StringIO(), io.StringIO()
    it = Interpreter(printer=printer, out=out, echo=True)
    status = repl(it, io.StringIO(text), out, err)
    assert status == 0
    return out.getvalue(), err.getvalue(), it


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
    out, err, _ = _session("LET(A = 1);\n\nLET(B = A/(A-1));\nLET(C = 2);\nFOO(X) + ;\n")
    assert err.splitlines() == [
        "<repl>:3:10: division by zero",
        "<repl>:5:10: expected an expression, found ';'",
    ]
    assert out == "A = 1\nC = 2\n"


def test_error_inside_a_procedure_defined_earlier_points_into_its_body():
    text = ("F_FUNCTION(F);\nF: F_PROCEDURE(S);\n  F_RETURN(1/(S-S));\nF_END F;\n"
            "LET(A = 1);\nF(A);\n")
    _, err, _ = _session(text)
    assert err == "<repl>:3:13: division by zero\n"


def test_quit_and_end_of_input_leave():
    out, _, _ = _session("LET(A = 1);\nquit\nLET(B = 2);\n")
    assert out == "A = 1\n"
    out, err, _ = _session("LET(A = 1);\nLET(B = \n")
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

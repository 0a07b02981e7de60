"""PUNCH_PLI and the C printer: text rules (the PL/I cannot be compiled here;
the C is compiled in test_compile.py)."""

from __future__ import annotations

import re

import pytest

from formac import NoRuleError, fn, parse, sym
from formac.core.functions import FUNCTIONS, FunctionSpec
from formac.printing import c as c_printer
from formac.printing import pli
from tests.printing.helpers import long_sum, rotor_assignments


def test_pli_statements_keep_the_margins():
    lines = pli.statement_lines("W", long_sum())
    assert lines[0].startswith("   W = 24*B(1)*B(2)*B(3)*CQ+")
    assert lines[-1].endswith(";") and sum(x.count(";") for x in lines) == 1
    for line in lines:
        assert 1 < len(line) <= 72 and line[0] == " " and line == line.rstrip()
    joined = "".join(x.strip() for x in lines)
    assert parse(joined.split(" = ", 1)[1].rstrip(";")) is long_sum()


@pytest.mark.parametrize(
    ("text", "single", "double"),
    [
        ("2*A**2", "2*A**2", "2*A**2"),
        ("1/3*A", "3.3333333E-01*A", "3.3333333333333331E-01*A"),
        ("SQRT(2)", "SQRT(2.0000000E+00)", "SQRT(2.0000000000000000E+00)"),
        ("1/A", "1/A", "1/A"),
        ("Q(1).(T)+X(3,4)", "X(3,4)+QD1T", "X(3,4)+QD1T"),
    ],
)
def test_pli_numbers(text, single, double):
    assert pli.expression(parse(text)) == single
    assert pli.expression(parse(text), double=True) == double


def test_pli_procedure():
    src = pli.procedure(list(rotor_assignments()), cse=True)
    lines = src.splitlines()
    assert lines[1] == " ROTOR: PROCEDURE (B, BETA, CQ, MB, MR, R, RHO, SQ, T, U, X, Y);"
    assert "   DECLARE (B(3), BETA(3), CQ, MB, MR, R(3), RHO(3), SQ, T(2), U(7)," in lines
    assert lines[-1] == " END ROTOR;"
    assert "FLOAT DECIMAL(16)" in pli.procedure(list(rotor_assignments()), double=True)
    for line in lines:
        assert 1 < len(line) <= 72 and line[0] == " "
    assert all(re.match(r"   (\w+(\(\d+(,\d+)*\))? = .*|DECLARE|/\*)", x) or x.startswith(" " * 6)
               for x in lines[2:-1])


@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("B(1)+X(3,4)", "B[0]+X[2][3]"),
        ("1/3*A", "1.0/3.0*A"),
        ("A**2/B**3", "A*A/(B*B*B)"),
        ("(A+B)**2", "pow(A+B, 2)"),
        ("A**5", "pow(A, 5)"),
        ("A**N+A**(2/3)", "pow(A, 2.0/3.0)+pow(A, N)"),
        ("ABS(A)+LOG(B)", "fabs(A)+log(B)"),
        ("U(3)(1).(T)", "UD1T[2]"),
        ("3000000000*A", "3000000000.0*A"),
    ],
)
def test_c_expressions(text, want):
    assert c_printer.expression(parse(text)) == want


def test_c_function_signature_and_outputs():
    src = c_printer.function([("Z", parse("A+B(2)")), ("W", parse("2*Z")),
                              ("X(2,3)", parse("Z*W"))], name="f")
    assert "void f(double A, const double B[2], double *Z, double *W, double X[2][3])" in src
    assert "    *Z = A+B[1];" in src and "    *W = 2*(*Z);" in src
    assert "    X[1][2] = (*W)*(*Z);" in src


def test_c_errors(monkeypatch):
    # FOO is put in the kernel's function registry for this test only (so that
    # FOO(A) is a canonical term), without a row of the C printer
    monkeypatch.setitem(FUNCTIONS, "FOO", FunctionSpec("FOO", 1, None, lambda v: None, abs))
    with pytest.raises(NoRuleError, match="FOO"):
        c_printer.function([("Z", fn("FOO", sym("A")))])
    with pytest.raises(NoRuleError, match="reserved"):
        c_printer.function([("Z", sym("double") + 1)])


def test_emit_dispatches_every_language():
    from formac.printing.emit import LANGUAGES, emit

    deck = [("Z", parse("SIN(A+B)+COS(A+B)"))]
    for lang in LANGUAGES:
        for cse_on in (False, True):
            assert "Z" in emit(lang, deck, cse=cse_on)
    assert "DOUBLE PRECISION" in emit("f77d", deck)
    with pytest.raises(NoRuleError, match="known"):
        emit("cobol", deck)

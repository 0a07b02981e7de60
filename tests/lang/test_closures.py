"""Compiled expressions (formac.lang.closures) against the stack machine.

An expression run more than once is compiled to closures; the first run uses
the stack machine of ``formac.lang.evaluate.run``.  Both must give the same
term, or the same error at the same line and column, for every expression:
checked on random expressions (hypothesis) and on the error cases of the
language, and through a DO loop (first iteration: stack machine; the rest:
closures).
"""

from __future__ import annotations

import io

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from formac.errors import FormacError
from formac.lang.closures import MAX_DEPTH, compile_expr
from formac.lang.evaluate import Resolver, run
from formac.lang.expr import parse_expr, subscripted_names
from formac.lang.interp import Interpreter
from formac.lang.lexer import tokenize


def _expr(text: str):
    ts = tokenize(text, "e")
    _, e = parse_expr(ts, 0, text, "e")
    return e, Resolver(text, "e", subscripted_names(ts))


def _outcome(f):
    try:
        return ("ok", f())
    except FormacError as e:
        return ("error", str(e))


def both_ways(text: str):
    e, res = _expr(text)
    compiled = compile_expr(e)
    assert compiled is not None, text
    stack = _outcome(lambda: run(e, res))  # a fresh Expr's first run: the stack machine
    assert e.fn is None
    return stack, _outcome(lambda: compiled(res))


ATOMS = ["A", "B", "C", "0", "1", "2", "3", "1.5", "B(1)", "U(2)", "Q.(T)", "Q(1).(T)",
         "U(3).(T)", "U(3)(1).(T)"]


@st.composite
def expressions(draw, depth=0):
    if depth > 4 or draw(st.integers(0, 3)) == 0:
        return draw(st.sampled_from(ATOMS))
    kind = draw(st.sampled_from(["bin", "bin", "bin", "neg", "paren", "call", "call2"]))
    if kind == "bin":
        op = draw(st.sampled_from(["+", "-", "*", "/", "**"]))
        a = draw(expressions(depth + 1))
        b = draw(expressions(depth + 1))
        return f"{a}{op}{b}"
    if kind == "neg":
        return "-" + draw(expressions(depth + 1))
    if kind == "paren":
        return "(" + draw(expressions(depth + 1)) + ")"
    if kind == "call":
        f = draw(st.sampled_from(["SIN", "COS", "EXPAND", "LOG", "SQRT"]))
        return f"{f}({draw(expressions(depth + 1))})"
    f = draw(st.sampled_from(["COEFF", "DERIV", "REPLACE", "HIGHPOW"]))
    a = draw(expressions(depth + 1))
    b = draw(st.sampled_from(["A", "B", "Q.(T)", "T"]))
    if f == "REPLACE":
        return f"REPLACE({a},{b},{draw(expressions(depth + 1))})"
    return f"{f}({a},{b})"


@pytest.mark.slow
@settings(max_examples=400, deadline=None)
@given(expressions())
def test_closures_and_the_stack_machine_agree(text):
    stack, compiled = both_ways(text)
    assert stack == compiled, text


@pytest.mark.parametrize("text", [
    "A/0", "A+B/(B-B)", "1/(A-A)*C", "NOSUCH(A)", "COEFF(A+B,A+B)", "REPLACE(A,B)",
    "DERIV(A,2)", "-(A/0)", "A-B/0+C", "\"J\"", "B(A)", "LOG(0.0)", "0**(-1)",
    "A+B+C/0", "SIN(A,B)", "EVAL(A,B,C)", "Q(1)(2,3).(T)",
])
def test_errors_are_the_same_error_at_the_same_place(text):
    stack, compiled = both_ways(text)
    assert stack[0] == "error", (text, stack)
    assert stack == compiled


def test_a_deep_expression_is_not_compiled_and_still_runs():
    text = "SIN(" * (MAX_DEPTH + 5) + "A" + ")" * (MAX_DEPTH + 5)
    e, res = _expr(text)
    assert compile_expr(e) is None
    first = run(e, res)
    assert run(e, res) is first  # the second run tried to compile, fell back
    assert run(e, res) is first


def test_a_do_loop_gives_the_same_values_on_every_iteration():
    # iteration 1 runs each expression on the stack machine, 2 and 3 compiled
    it = Interpreter(printer="linear", out=io.StringIO())
    it.run_text('DO J=1 TO 3; LET(J="J"); LET(X(J) = (A+J)**2 - J*B/(J+1) + SIN(-A*J)); '
                "END;", "loop")
    want = {j: f"(A+{j})**2-{j}*B/{j + 1}-SIN({j}*A)" for j in (1, 2, 3)}
    from formac import parse, sym

    for j, text in want.items():
        assert it.bindings[sym("X", (j,))] is parse(text)
    it.close()


def test_an_error_in_the_third_iteration_is_located_in_the_compiled_expression():
    it = Interpreter(printer="linear", out=io.StringIO())
    with pytest.raises(FormacError) as info:
        it.run_text('DO J=1 TO 3; LET(J="J");\n  LET(X = A/(J-3));\nEND;', "loop")
    assert info.value.line == 2
    assert info.value.column == 12  # the '/'
    assert "zero" in str(info.value)
    it.close()

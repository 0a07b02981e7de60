"""formac.parse: the one-line form, and its errors with line and column."""

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from formac import FormacError, FormacSyntaxError, impl, parse, sym


@pytest.mark.parametrize(
    ("text", "column", "fragment"),
    [
        ("A+*B", 3, "expected an expression"),
        ("A+", 3, "end of the input"),
        ("SIN(A", 6, "to close 'SIN('"),
        ("(A+B", 5, "to close '('"),
        ("A+B)", 4, "unexpected ')'"),
        ("A ? B", 3, "unexpected character"),
        ("Q(1)(2)", 8, "expected '.('"),
    ],
)
def test_syntax_errors_name_the_column(text, column, fragment):
    with pytest.raises(FormacSyntaxError) as ei:
        parse(text)
    assert ei.value.line == 1 and ei.value.column == column
    assert fragment in ei.value.msg


def test_error_on_second_line():
    with pytest.raises(FormacSyntaxError) as ei:
        parse("A+\n  *B")
    assert (ei.value.line, ei.value.column) == (2, 3)


def test_evaluation_errors_are_located():
    with pytest.raises(FormacError) as ei:
        parse("A + B(X)")
    assert ei.value.column == 5 and "integer" in ei.value.msg
    with pytest.raises(FormacError) as ei:
        parse("1 + A/0")
    assert ei.value.column == 6


def test_implicit_function_notation():
    T = sym("T")
    assert parse("Q.(T)") is impl(sym("Q"), [T])
    assert parse("Q(1).(T)") is impl(sym("Q"), [T], (1,))  # dQ/dT
    assert parse("U(3)(1).(T)") is impl(sym("U", (3,)), [T], (1,))
    assert parse("U(3)(0).(T)") is impl(sym("U", (3,)), [T])
    # U is known to be subscripted: U(4).(T) is the function U(4), not d4U/dT4
    assert parse("U(4).(T)", subscripted={"U"}) is impl(sym("U", (4,)), [T])


def test_round_trip_of_printed_forms():
    for text in ["-BETA(1)-RHO(1)+MR*(2*CQ*B(3)*R(3)-B(2)**2)", "A**(1/2)", "1/(A+B)**2",
                 "2*A/(3*B)", "-A/3", "SIN(Q.(T))*Q(1).(T)", "X(3,4)**N", "0.25*A+1e-05",
                 "(2*A)**(1/2)", "(-2)**(1/3)", "U(3)(0).(T)*U(3)"]:
        e = parse(text)
        assert parse(str(e)) is e, text


@pytest.mark.parametrize("token", ["J", "UD", "7", "2.5", "1D3", '"J"'])
@pytest.mark.parametrize("after", ["", ";", ")", ",", " B", ".", "=", ":"])
def test_a_lone_operand_parses_as_the_full_walk_does(token, after):
    # parse_expr reads a lone name, number or string without its frames; the
    # full walk reads the same operand in parentheses: the same code, and it
    # stops at the same token
    from formac.lang.expr import parse_expr
    from formac.lang.lexer import tokenize

    ts = tokenize(token + after)
    i, e = parse_expr(ts, 0, token + after)
    wrapped = "(" + token + ")" + after
    wi, we = parse_expr(tokenize(wrapped), 0, wrapped)
    assert i == 1 and wi == 3
    assert e.code == tuple((ins[0], ins[1] - 1, *ins[2:]) for ins in we.code)
    assert e.pos == 0


@pytest.mark.parametrize("text", ["J+1", "J(1)", "J.(T)", "J**2", "7*A", "-J"])
def test_an_operand_that_goes_on_takes_the_full_walk(text):
    from formac.lang.expr import parse_expr
    from formac.lang.lexer import tokenize

    i, e = parse_expr(tokenize(text), 0, text)
    assert len(e.code) > 1 and i == len(tokenize(text)) - 1  # (all but the END token)


def _subscripted_names_reference(ts):
    """The plain definition: at each ')', the group it closes held only integer
    literals and commas (nested groups aside), or not."""
    from formac.lang.names import CALLABLE_NAMES

    def op(t, text):
        return t.kind == "OP" and t.text == text

    found, stack = set(), []
    for j, t in enumerate(ts):
        if op(t, "("):
            stack.append([j, True])
        elif op(t, ")"):
            if not stack:
                continue
            k, simple = stack.pop()
            if k == 0 or j + 1 >= len(ts):
                continue
            name = ts[k - 1]
            if name.kind != "NAME" or name.text in CALLABLE_NAMES:
                continue
            after = ts[j + 1]
            orders = op(after, ".") and j + 2 < len(ts) and op(ts[j + 2], "(")
            if not simple or op(after, "(") or not orders:
                found.add(name.text)
        elif stack and not (t.kind == "INT" or op(t, ",")):
            stack[-1][1] = False
    return found


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(["Q", "U", "X", "SIN", "1", "2", "J", "(", ")", ",", ".",
                                 "+", "*", '"J"', "(1)", "(J)", "(1,2)", "((1))", ".(T)"]),
                max_size=30))
@example(["U", "(J)", ".(T)"])  # a subscript
@example(["Q", "(1)", ".(T)", "+", "Q", "(1,2)", ".(T)"])  # derivative orders only
@example(["Q", "((1))", ".(T)"])
def test_subscripted_names_follows_its_definition(pieces):
    from formac.lang.expr import subscripted_names
    from formac.lang.lexer import tokenize

    ts = tokenize(" ".join(pieces))
    assert subscripted_names(ts) == _subscripted_names_reference(ts)

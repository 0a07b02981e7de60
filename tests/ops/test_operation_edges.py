"""Edges of the operations, worked by hand: HIGHPOW and LOWPOW of 0, REPLACE
with its arguments in one list, a root target where its base is also inside
a function, what DIFF/CHAIN declarations refuse, and LOG at the edge of its
domain."""

from __future__ import annotations

import math
from fractions import Fraction

import pytest

from formac import (
    ChainRules,
    FormacEvalError,
    NoRuleError,
    NotAKernelError,
    coeff,
    deriv,
    evaluate,
    expand,
    fn,
    highpow,
    lowpow,
    num,
    parse,
    replace,
    sym,
)
from formac.core.functions import FUNCTIONS, FunctionSpec, UnknownFunctionError
from formac.ops.replace import replace_args

P = parse


def test_highpow_and_lowpow_of_zero_are_zero():
    # (the last is 0 only once expanded)
    for zero in (P("0"), expand(P("A-A")), P("(A+B)**2-A**2-2*A*B-B**2")):
        assert highpow(zero, P("A")) == 0
        assert lowpow(zero, P("A")) == 0


@pytest.mark.parametrize("op", [highpow, lowpow])
def test_highpow_and_lowpow_name_themselves_when_refusing_a_sum(op):
    with pytest.raises(NotAKernelError, match=f"^{op.__name__.upper()} needs a kernel"):
        op(P("A"), P("A+B"))


def test_replace_args_follows_the_divisibility_rule_unless_told_literal():
    # CQ**3 holds CQ**2 once: CQ * X
    assert replace_args([P("CQ**3"), P("CQ**2"), P("X")]) is P("CQ*X")
    assert replace_args([P("CQ**3"), P("CQ**2"), P("X")], literal=True) is P("CQ**3")
    # the pairs in turn: CQ**4 -> X**2 -> Y**2
    assert replace_args([P("CQ**4"), P("CQ**2"), P("X"), P("X"), P("Y")]) is P("Y**2")


@pytest.mark.parametrize(("expr", "want"), [
    # X = (X**(1/2))**2 = L**2, also inside SIN; X**(3/2) = L**3
    ("X*SIN(X)", "L**2*SIN(L**2)"),
    ("X**(3/2)*SIN(X)", "L**3*SIN(L**2)"),
    ("X*SIN(X) + X", "L**2*SIN(L**2) + L**2"),
])
def test_a_root_target_reaches_its_base_inside_functions_of_a_product(expr, want):
    assert replace(P(expr), P("X**(1/2)"), P("L")) is P(want)


def test_chain_rule_declarations_refuse_what_is_not_a_name():
    rules = ChainRules()
    with pytest.raises(FormacEvalError, match=r"^DIFF needs a name, got A\+B$"):
        rules.declare(P("A+B"), P("C"))
    with pytest.raises(FormacEvalError, match=r"^DIFF: the variable must be a name, got A\+B$"):
        rules.declare(sym("S"), P("C"), P("A+B"))
    assert len(rules) == 0
    rules.declare(sym("S"), P("C"), sym("V"))  # a name as the variable is accepted
    assert sym("S") in rules


@pytest.mark.parametrize("x", [0, Fraction(-1, 2), -2.0])
def test_log_outside_its_domain_is_a_named_error(x):
    with pytest.raises(FormacEvalError, match="LOG of a non-positive number"):
        evaluate(P("LOG(X)"), {"X": x})


@pytest.mark.parametrize("x", [Fraction(1, 2), 0.25, 3])
def test_log_inside_its_domain(x):
    assert evaluate(P("LOG(X)"), {"X": x}) == pytest.approx(math.log(x), rel=1e-15)


@pytest.mark.parametrize(("y", "x", "want"), [
    (0, 2, 0), (0, 1, 0), (0, Fraction(1, 3), 0),   # on the positive axis: exactly 0
    (1, 2, math.atan2(1, 2)), (0, -2, math.pi), (2, 0, math.pi / 2), (-1, 1, -math.pi / 4),
])
def test_atan2_is_exact_on_the_positive_axis_only(y, x, want):
    got = evaluate(P("ATAN2(Y, X)"), {"Y": y, "X": x})
    if want == 0:
        assert got == 0 and type(got) is int
    else:
        assert type(got) is float and got == pytest.approx(want, rel=1e-15)
    # the origin is not on the positive axis: no exact value there
    assert type(evaluate(P("ATAN2(Y, X)"), {"Y": 0, "X": 0})) is float


def test_deriv_of_a_function_without_a_rule_names_it(monkeypatch):
    # FOO is put in the kernel's function registry for this test only: it has
    # values but no derivative rule
    monkeypatch.setitem(FUNCTIONS, "FOO", FunctionSpec("FOO", 1, None, lambda v: None, abs))
    with pytest.raises(NoRuleError, match=r"^DERIV: no derivative rule for function FOO$"):
        deriv(fn("FOO", sym("A")), sym("A"))


@pytest.mark.parametrize(("name", "x", "message"), [
    ("LOG", -1.0, r"^LOG\(-1\.0\): LOG of a non-positive number \(-1\.0\)$"),
    ("ASIN", 2.0, r"^ASIN\(2\.0\): ASIN outside \[-1, 1\] \(2\.0\)$"),
])
def test_a_function_of_a_float_outside_its_domain_says_which_call(name, x, message):
    with pytest.raises(FormacEvalError, match=message):
        fn(name, num(x))


def test_replace_of_a_power_reaches_inside_functions_of_a_sum_of_products():
    # A**2 inside SIN of a product in a sum: C*SIN(C), not C*SIN(A**2)
    assert replace(P("A**2*SIN(A**2) + B"), P("A**2"), P("C")) is P("C*SIN(C) + B")
    assert replace(P("A**3*COS(A**2*B) + B"), P("A**2"), P("C")) is P("A*C*COS(B*C) + B")


def test_functions_at_float_points_give_floats():
    # exact values only at exact points: COS(0.0) is the float 1.0
    for text, want in (("COS(X)", 1.0), ("SIN(X)+ATAN2(X, 1)", 0.0), ("EXP(X)", 1.0)):
        got = evaluate(P(text), {"X": 0.0})
        assert type(got) is float and got == want


def test_coeff_of_the_number_one_says_why_it_is_no_kernel():
    with pytest.raises(NotAKernelError, match=r"^COEFF: the second argument is the number 1"):
        coeff(P("A"), P("1"))
    with pytest.raises(NotAKernelError, match=r"^COEFF needs a kernel .* got a number: 1 "):
        coeff(P("A"), P("1"), 2)


def test_an_unknown_function_lists_the_known_ones():
    with pytest.raises(UnknownFunctionError,
                       match=r"^unknown function FOO \(known: ABS, ACOS, ASIN, ATAN, ATAN2, COS,"):
        fn("FOO", sym("A"))

"""REPLACE's refusals and its shortcut for targets that cannot occur.

``replace`` skips a pair when the Bloom masks prove its target is absent;
these check that a refused target is still refused there, and that a
skipped pair leaves the term as the full walk would (the term itself).
"""

from __future__ import annotations

import re

import pytest

from formac import parse, replace
from formac.errors import FormacEvalError


@pytest.mark.parametrize("target, message", [
    ("3", "a number (3) cannot be a target"),
    ("2*A", "the target 2*A has a numeric coefficient"),
])
@pytest.mark.parametrize("where", ["C+D", "A*B+2*A", "SIN(A)"])
def test_a_refused_target_is_refused_whether_or_not_it_occurs(target, message, where):
    with pytest.raises(FormacEvalError, match=re.escape(message)):
        replace(parse(where), parse(target), parse("X"))


@pytest.mark.parametrize("target", ["A", "SIN(A)", "Q.(T)", "A**2", "A*B", "A+B", "A**N"])
@pytest.mark.parametrize("literal", [False, True])
def test_an_absent_target_leaves_the_term_itself(target, literal):
    t = parse("C*D+SIN(C)**2+Q.(S)")
    assert replace(t, parse(target), parse("X"), literal=literal) is t


def test_a_target_present_after_an_earlier_pair_is_still_replaced():
    # the second pair's target appears only through the first replacement
    assert replace(parse("C+D"), parse("C"), parse("A"), parse("A"), parse("X")) is parse("D+X")


def test_replace_args_takes_the_expression_and_pairs_in_one_list():
    # REPLACE(A*B+C, A, C, C, 2) by hand: A -> C gives C*B+C, then C -> 2 gives 2*B+2
    from formac.ops.replace import replace_args

    e, a, c, two = parse("A*B+C"), parse("A"), parse("C"), parse("2")
    args = [e, a, c, c, two]
    assert replace_args(args) is parse("2*B+2")
    assert replace_args(args) is replace(e, a, c, c, two)
    assert args == [e, a, c, c, two]  # the caller's list is left as it was
    with pytest.raises(FormacEvalError, match="got 3 argument"):
        replace_args([e, a, c, c])


@pytest.mark.parametrize("e, old, new, want", [
    # two factors become one: their exponents add (worked by hand)
    ("A*B", "A", "B", "B**2"),
    ("A*B*C", "A", "B", "B**2*C"),
    ("A*B**2*C", "C", "B", "A*B**3"),
    ("A*B*C*D*E*F*G*H*K*L", "A", "L", "B*C*D*E*F*G*H*K*L**2"),  # (more than 8 factors)
    # two summands become one: their coefficients add
    ("A+B", "A", "B", "2*B"),
    ("A*C+2*B*C+D", "A", "2*B", "4*B*C+D"),
    ("A+B+C+D+E+F+G+H+K+L", "A", "L", "B+C+D+E+F+G+H+K+2*L"),
])
def test_children_that_become_equal_are_collected(e, old, new, want):
    assert replace(parse(e), parse(old), parse(new)) is parse(want)


@pytest.mark.parametrize("e, old, new, want", [
    # a power target is matched as a whole, before anything inside it is
    # rewritten: X**(1/2) holds X**(1/2) once (was (L**2)**(1/2))
    ("X**(1/2)", "X**(1/2)", "L", "L"),
    # the divisibility rule with rational exponents: 3/2 holds 1/2 three times
    # (was (L**2)**(3/2), which is not L**3 for L < 0)
    ("X**(3/2)", "X**(1/2)", "L", "L**3"),
    ("X**(1/3)", "X**(1/3)", "L", "L"),
    ("X**(3/2)", "X**(1/2)", "SIN(Q)", "SIN(Q)**3"),  # the value may be any expression
    # 7/4 holds 1/2 three times, 1/4 is left; a bare X is X**1, twice 1/2
    ("X**(7/4)", "X**(1/2)", "L", "L**3*X**(1/4)"),
    ("X+SIN(X)", "X**(1/2)", "L", "L**2+SIN(L**2)"),
    # exponents of the other sign, smaller ones and symbolic ones hold no X**(1/2)
    ("X**(-3/2)+X**(1/3)+X**N", "X**(1/2)", "L", "X**(-3/2)+X**(1/3)+X**N"),
    ("X**(-3/2)", "X**(-1/2)", "L", "L**3"),
    # a product target: X**(1/2)*Y**(1/2) is once in X**(1/2)*Y**(3/2)
    ("X**(1/2)*Y**(3/2)", "X**(1/2)*Y**(1/2)", "L", "L*Y"),
    # a sum under a fractional power, as a factor and bare (a function's argument)
    ("Z*(X+Y)**(1/2)+SIN(X+Y)", "(X+Y)**(1/2)", "L", "Z*L+SIN(L**2)"),
    # a rebuilt product meets a symbolic power of the new factor: X**A*X is X**(A+1)
    ("X**A*Y", "Y", "X", "X**(A+1)"),
])
def test_power_targets(e, old, new, want):
    assert replace(parse(e), parse(old), parse(new)) is parse(want)


def test_a_fractional_power_target_is_right_for_a_negative_value():
    # X**(3/2) with X**(1/2) -> L: L**3, also for L = -2 (where (L**2)**(3/2) is 8)
    from formac import evaluate

    r = replace(parse("X**(3/2)"), parse("X**(1/2)"), parse("L"))
    assert evaluate(r, {"L": -2}) == -8

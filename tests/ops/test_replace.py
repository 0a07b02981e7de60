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

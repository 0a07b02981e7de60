"""REPLACE of a sum target that has a constant, and DIFF/CHAIN rules that
meet derivative kernels, worked by hand.

A sum target ``A+B+1`` is a literal sub-sum: a sum matches when it holds
every term of the target, the constant included, with one common ratio ``r``
(``2*A+2*B+2`` holds it with ``r = 2``), and those terms become ``r`` times
the value.  A CHAIN rule says what the first derivative of a name or of an
order-0 implicit function is; a derivative kernel ``Q(1).(T)`` that is
already in the term is a function of its own and differentiates to
``Q(2).(T)``.
"""

from __future__ import annotations

from fractions import Fraction

import pytest

from formac import ChainRules, deriv, evaluate, parse, replace, sym

P = parse
T = sym("T")


# ---- REPLACE: sum targets with a constant ---------------------------------------------

@pytest.mark.parametrize(("expr", "target", "want"), [
    ("A+B+1", "A+B+1", "X"),
    ("2*A+2*B+2+C", "A+B+1", "2*X+C"),                 # r = 2: 2*(A+B+1) -> 2*X
    ("3*A+3*B+3", "A+B+1", "3*X"),
    ("-A-B-1", "A+B+1", "-X"),                          # r = -1
    ("A/2+B/2+1/2+C", "A+B+1", "X/2+C"),                # r = 1/2
    ("2*A+2*B-4", "A+B-2", "2*X"),                      # a negative constant: -4 = 2*(-2)
    ("SIN(A+B+1)+A+B", "A+B+1", "SIN(X)+A+B"),          # inside a function; the sum A+B lacks the 1
    # the sum's own constant stays when the target has none
    ("A+B+C+1", "A+B", "X+C+1"),
    ("2*A+2*B+5", "A+B", "2*X+5"),
    ("2*A+2*B+5*C", "A+B", "2*X+5*C"),                  # the other terms keep their coefficients
    ("2*A+2", "A+1", "2*X"),                            # a target of one term and a constant
    # the ratio is the sum's coefficient over the target's, for every term
    ("4*A+2*B", "2*A+B", "2*X"),
    ("4*A+6*B", "2*A+3*B", "2*X"),
    ("4.0*A+2.0*B", "2*A+B", "2.0*X"),                  # float coefficients give a float ratio
    ("1.5*A+1.5*B+1.5", "A+B+1", "1.5*X"),
    # not a match: the terms are there, but not all with one ratio
    ("A+B+3", "A+B+1", "A+B+3"),                        # the constant 3 is not 1 times r = 1
    ("A+B", "A+B+1", "A+B"),                            # no constant at all
    ("A+2*B+1", "A+B+1", "A+2*B+1"),                    # B's ratio is 2, A's is 1
    ("2*A+2*B+1", "A+B+1", "2*A+2*B+1"),                # the constant's ratio is 1, A's is 2
    ("4*A+3*B", "2*A+3*B", "4*A+3*B"),                  # A's ratio is 2, B's is 1
    ("A+C+SIN(B)", "A+B", "A+C+SIN(B)"),                # B is only inside a function
])
def test_sum_targets_with_a_constant(expr, target, want):
    assert replace(P(expr), P(target), P("X")) is P(want)


def test_a_matched_sum_with_a_constant_keeps_its_value():
    # 2*A+2*B+2+C with A+B+1 -> X: at X = A+B+1 the value is that of the original
    e, got = P("2*A+2*B+2+C"), replace(P("2*A+2*B+2+C"), P("A+B+1"), P("X"))
    a, b, c = Fraction(1, 3), Fraction(-2, 5), Fraction(7, 2)
    assert evaluate(got, {"X": a + b + 1, "C": c}) == evaluate(e, {"A": a, "B": b, "C": c})


# ---- CHAIN rules meeting derivative kernels ------------------------------------------

def q_rule() -> ChainRules:
    """DIFF(Q) = CHAIN(U.(T)): dQ/dT is U.(T)."""
    rules = ChainRules()
    rules.declare(sym("Q"), P("U.(T)"))
    return rules


@pytest.mark.parametrize(("expr", "first", "second"), [
    ("Q.(T)", "U.(T)", "U(1).(T)"),
    # a derivative kernel already present is its own function: Q(1)' = Q(2)
    ("Q(1).(T)", "Q(2).(T)", "Q(3).(T)"),
    ("Q(1).(T)+Q.(T)", "Q(2).(T)+U.(T)", "Q(3).(T)+U(1).(T)"),
    # product rule: (Q Q1)' = Q' Q1 + Q Q1' = U Q1 + Q Q2
    ("Q.(T)*Q(1).(T)", "U.(T)*Q(1).(T)+Q.(T)*Q(2).(T)",
     "U(1).(T)*Q(1).(T)+2*U.(T)*Q(2).(T)+Q.(T)*Q(3).(T)"),
    # chain rule: COS(Q)' = -SIN(Q) U;  '' = -COS(Q) U**2 - SIN(Q) U1
    ("COS(Q.(T))", "-SIN(Q.(T))*U.(T)", "-COS(Q.(T))*U.(T)**2-SIN(Q.(T))*U(1).(T)"),
    # the rule applies through the argument: dQ.(a)/dT = U.(T) * da/dT
    ("Q.(T**2)", "2*T*U.(T)", "2*T*U(1).(T)+2*U.(T)"),
    # the rule is for a function of one argument; F has none
    ("F.(Q.(T),T)", "F(0,1).(Q.(T),T)+F(1,0).(Q.(T),T)*U.(T)", None),
    ("Q.(A)", "0", "0"),                                 # free of T
])
def test_a_chain_rule_meets_derivative_kernels(expr, first, second):
    rules = q_rule()
    assert deriv(P(expr), T, rules=rules) is P(first)
    if second is not None:
        assert deriv(P(expr), T, 2, rules=rules) is P(second)


def test_the_chain_rule_does_not_replace_a_derivative_kernel_of_the_same_base():
    # without the rule, Q.(T) and Q(1).(T) differentiate the same way the rule leaves Q(1)
    rules = q_rule()
    assert deriv(P("Q(1).(T)"), T, rules=rules) is deriv(P("Q(1).(T)"), T)
    assert deriv(P("Q.(T)"), T, rules=rules) is not deriv(P("Q.(T)"), T)


def test_chain_rules_of_atoms_give_second_derivatives_through_derivative_kernels():
    # S, C stand for SIN(Q.(T)), COS(Q.(T)): S' = C Q1, C' = -S Q1, so
    # S'' = C' Q1 + C Q2 = -S Q1**2 + C Q2
    rules = ChainRules()
    S, C = sym("S"), sym("C")
    rules.declare(S, P("C*Q(1).(T)"))
    rules.declare(C, P("-S*Q(1).(T)"))
    assert deriv(S, T, 2, rules=rules) is P("C*Q(2).(T)-S*Q(1).(T)**2")
    # (S**2 + C**2)'' = 0: the rules keep the circle's radius
    assert deriv(P("S**2+C**2"), T, 2, rules=rules) is P("0")


def test_a_chain_rule_in_another_variable():
    # DIFF(S, V) = CHAIN(W): S depends on V only
    rules = ChainRules()
    rules.declare(sym("S"), sym("W"), sym("V"))
    assert deriv(P("S**2"), sym("V"), rules=rules) is P("2*S*W")
    assert deriv(P("S**2"), T, rules=rules) is P("0")
    assert deriv(P("SIN(S)"), sym("V"), rules=rules) is P("W*COS(S)")

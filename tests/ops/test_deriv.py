"""DERIV: rules worked by hand."""

import pytest

from formac import ChainRules, NotAKernelError, deriv, parse, sym

T, X, Y = sym("T"), sym("X"), sym("Y")


@pytest.mark.parametrize(
    ("expr", "var", "expected"),
    [
        ("X**3", "X", "3*X**2"),
        ("A*X**2+B*X+C", "X", "2*A*X+B"),
        ("1/X", "X", "-1/X**2"),
        ("X**(1/2)", "X", "X**(-1/2)/2"),
        ("SIN(X)", "X", "COS(X)"),
        ("COS(X)", "X", "-SIN(X)"),
        ("SIN(X**2)", "X", "2*X*COS(X**2)"),
        ("EXP(A*X)", "X", "A*EXP(A*X)"),
        ("LOG(X)", "X", "1/X"),
        ("TAN(X)", "X", "1+TAN(X)**2"),
        ("ATAN(X)", "X", "1/(1+X**2)"),
        ("ACOS(X)", "X", "-(1-X**2)**(-1/2)"),
        # d ATAN2(y, x) = (x dy - y dx)/(x**2 + y**2)
        ("ATAN2(Y, X)", "Y", "X/(X**2+Y**2)"),
        ("ATAN2(Y, X)", "X", "-Y/(X**2+Y**2)"),
        ("ATAN2(A*X, B)", "X", "A*B/(B**2+A**2*X**2)"),
        ("ATAN2(X, X)", "X", "0"),  # the angle of (X, X) is constant
        ("SQRT(X)", "X", "1/(2*SQRT(X))"),
        ("(A+X)**3", "X", "3*(A+X)**2"),  # the chain rule keeps the sum unexpanded
        ("A**X", "X", "A**X*LOG(A)"),
        ("X*SIN(X)", "X", "SIN(X)+X*COS(X)"),
        ("A*B", "X", "0"),
        ("Q.(T)", "T", "Q(1).(T)"),
        ("Q(1).(T)", "T", "Q(2).(T)"),
        ("U(3)(0).(T)", "T", "U(3)(1).(T)"),
        ("COS(Q.(T))", "T", "-SIN(Q.(T))*Q(1).(T)"),
        ("F.(X,Y)", "X", "F(1,0).(X,Y)"),
        ("F.(X**2,Y)", "X", "2*X*F(1,0).(X**2,Y)"),
        ("F.(X,X)", "X", "F(1,0).(X,X)+F(0,1).(X,X)"),
    ],
)
def test_rules(expr, var, expected):
    assert deriv(parse(expr), parse(var)) is parse(expected)


def test_higher_and_mixed_orders():
    assert deriv(parse("SIN(T)"), T, 2) is parse("-SIN(T)")
    assert deriv(parse("X**4"), X, 3) is parse("24*X")
    # d/dA d2/dB2 of A**2*B**3 = 2A * 6B = 12AB
    assert deriv(parse("A**2*B**3"), sym("A"), 1, sym("B"), 2) is parse("12*A*B")
    assert deriv(parse("X**2"), X, 0) is parse("X**2")


def test_chain_rule_for_implicit_function():
    rules = ChainRules()
    rules.declare(sym("Q"), parse("U(4).(T)", subscripted={"U"}), None)
    # d/dT COS(Q.(T)) = -SIN(Q.(T)) * U(4).(T)
    got = deriv(parse("COS(Q.(T))"), T, rules=rules)
    assert got is parse("-SIN(Q.(T))*U(4).(T)", subscripted={"U"})


def test_chain_rule_for_an_atom():
    # S and C stand for SIN(Q.(T)) and COS(Q.(T)): DIFF(S) = CHAIN(C*Q(1).(T))
    rules = ChainRules()
    S, C = sym("S"), sym("C")
    rules.declare(S, parse("C*Q(1).(T)"))
    rules.declare(C, parse("-S*Q(1).(T)"))
    assert deriv(S, T, rules=rules) is parse("C*Q(1).(T)")
    # S**2 + C**2 is constant: its derivative is 2S C Q' - 2C S Q' = 0
    assert deriv(parse("S**2+C**2"), T, rules=rules) is parse("0")
    # with respect to another variable S is a constant
    assert deriv(S, X, rules=rules) is parse("0")


def test_variable_must_be_a_kernel():
    for bad in ("A+B", "2", "A*B"):
        with pytest.raises(NotAKernelError):
            deriv(X, parse(bad))

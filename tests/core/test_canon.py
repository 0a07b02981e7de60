"""Automatic simplification rules, one by one (hand results)."""

from fractions import Fraction

import pytest

from formac import FormacZeroDivisionError, fn, impl, num, parse, sym

A, B, X = sym("A"), sym("B"), sym("X")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("A+A", "2*A"),
        ("CQ*CQ", "CQ**2"),
        ("X**0", "1"),
        ("0*X", "0"),
        ("X*X**(-1)", "1"),
        ("SIN(0)", "0"),
        ("COS(0)", "1"),
        ("EXP(0)", "1"),
        ("LOG(1)", "0"),
        ("SIN(-X)", "-SIN(X)"),
        ("COS(-X)", "COS(X)"),
        ("TAN(-X)", "-TAN(X)"),
        ("-(A+B)", "-A-B"),  # a number times one sum is distributed (Appendix B, Y(2))
        ("2*(A+B)", "2*A+2*B"),
        ("(A*B)**2", "A**2*B**2"),
        ("4**(1/2)", "2"),
        ("8**(2/3)", "4"),
        ("2**(1/2)*2**(1/2)", "2"),
        ("2**(3/2)", "2*2**(1/2)"),
        ("A-A", "0"),
        ("(A+B)-(B+A)", "0"),
        ("A/A", "1"),
        ("3*A/6", "A/2"),
    ],
)
def test_rule(text, expected):
    assert parse(text) is parse(expected)
    assert str(parse(text)) == expected


def test_no_automatic_expansion():
    # (A+B)**3 and MR*(A+B) stay as written
    assert str(parse("(A+B)**3")) == "(A+B)**3"
    assert str(parse("MR*(A+B)")) == "MR*(A+B)"
    assert parse("(A+B)**2").head == "MUL"


def test_interning_and_order_independence():
    assert parse("A+B+C") is parse("C+B+A") is parse("B+(C+A)")
    assert parse("A*B*C") is parse("C*(B*A)")
    assert sym("B", (1,)) is parse("B(1)")
    assert fn("SIN", X) is parse("SIN(X)")
    assert impl(sym("Q"), [sym("T")]) is parse("Q.(T)")


def test_floats_are_kept_apart_from_exact_numbers():
    # 0.5 == Fraction(1, 2) in Python, but 0.5*A is not A/2
    assert parse("0.5*A") is not parse("A/2")
    assert parse("1.0*A") is not A
    assert parse("0.5*A") is parse("A*0.5")


def test_a_float_sum_factor_gives_up_its_sign_only_and_takes_the_coefficient_in():
    # negating a float is exact, dividing is not: -0.5-0.5*A is -(0.5+0.5*A) as a
    # factor; the rest of the coefficient goes into the sum (multiplying, as
    # 2*(0.5+A) is distributed), so 2.0*(0.5+0.5*A) is the sum 1.0+1.0*A there
    e = parse("(-0.5-0.5*A)*B")
    assert e.args[0] == -1 and type(e.args[0]) is int
    assert e is parse("-(0.5+0.5*A)*B") is parse("B*(-1)*(0.5+0.5*A)")
    assert parse("(1.0+1.0*A)*B") is parse("2.0*(0.5+0.5*A)*B")
    e = parse("-3*(0.5+A)*B")  # 3*0.5 is 1.5: B*(1.5+3*A), negated
    assert e.args == (-1, parse("B*(1.5+3*A)").args[1])
    # the sign stays out, whichever sum it came from
    assert parse("-3*(0.5+A)*B") is parse("(-1.5-3*A)*B") is parse("(0.5+A)*(-3*B)")


def test_a_float_sum_factor_takes_in_a_coefficient_between_0_and_1_with_its_sign():
    # 1/2 is positive: it goes into 0.5+A whole, 0.5/2 = 0.25 and A/2, and the
    # product is B*(0.25+A/2) with the coefficient 1 (not -1 and -(0.25+A/2))
    e = parse("(1/2)*(0.5+A)*B")
    assert e.args[0] == 1 and type(e.args[0]) is int
    assert e is parse("B*(0.25+A/2)")


def test_a_sum_with_floats_only_in_its_terms_takes_the_coefficient_in_too():
    # 1+0.5*A has the exact constant 1 and the float 0.5: 3 goes in, 3+1.5*A
    e = parse("3*(1+0.5*A)*B")
    assert e.args[0] == 1 and type(e.args[0]) is int
    assert e is parse("B*(3+1.5*A)")


def test_a_float_sum_to_a_power_other_than_1_does_not_take_the_coefficient_in():
    # (0.5+A)**2 times 2 is not (1.0+2*A)**2 nor (1.0+2*A): the 2 stays outside
    e = parse("2*(0.5+A)**2*B")
    assert e.args == (2, ((sym("B"), 1), (parse("0.5+A"), 2)))


def test_a_float_sum_that_would_lose_a_term_to_underflow_keeps_its_coefficient():
    # 1e-300 * 1e-300 is 1e-600, below the smallest double (about 4.9e-324): it
    # is 0.0, so taking the 1e-300 into 1e-300*A+B+C would drop the A term; the
    # product stays 1e-300 * X * (1e-300*A+B+C)
    from formac.core.canon import add_seq, mul_seq

    a, b, c, x = (sym(s) for s in "ABCX")
    s = add_seq([mul_seq([num(1e-300), a]), b, c])
    assert len(s.args[1]) == 3
    e = mul_seq([num(1e-300), s, x])
    assert e.args[0] == 1e-300
    assert sorted(str(f) for f, _ in e.args[1]) == sorted([str(s), "X"])


def test_float_arguments_fold():
    assert parse("SIN(0.5)").value == pytest.approx(0.479425538604203)


def test_division_by_zero():
    with pytest.raises(FormacZeroDivisionError):
        parse("A/0")
    with pytest.raises(FormacZeroDivisionError):
        parse("0**(-1)")


def test_terms_are_immutable():
    t = parse("A+B")
    with pytest.raises(AttributeError):
        t.head = "MUL"


def test_exact_big_numbers():
    assert parse("10**30+1").value == 10**30 + 1
    assert num(Fraction(6, 4)).value == Fraction(3, 2)


def test_a_float_multiple_of_a_sum_adds_no_float_constant():
    # 1 + 1.0*(A+B) is 1+1.0*A+1.0*B however it is built: the sum's missing
    # constant is the exact 0, and 1.0*0 must not make the 1 a float (REPLACE's
    # rebuild made 1.0+1.0*A+1.0*B; found by the random property runs)
    from formac.core.canon import add_seq, linear_combination, mul_seq
    from formac.core.graph import rebuild

    a, b = sym("A"), sym("B")
    want = add_seq([num(1), mul_seq([num(1.0), a + b])])
    assert want.args[0] == 1 and type(want.args[0]) is int
    assert linear_combination([(a + b, 1.0)], 1) is want
    assert rebuild(parse("1+1.0*A"), [a + b]) is want


def test_a_product_with_a_factor_replaced_by_0_is_the_float_0_when_floats_join_in():
    # A*B with A -> 0 and B -> 1.5*A is 0*1.5*A: the float 0.0, as the
    # constructors make it (REPLACE's fast rebuild made the exact 0)
    from formac.core.canon import mul_seq
    from formac.core.graph import rebuild

    want = mul_seq([num(0), parse("1.5*A")])
    assert want is num(0.0)
    assert rebuild(parse("A*B"), [num(0), parse("1.5*A")]) is want
    assert rebuild(parse("A*B"), [num(0), sym("B")]) is num(0)


@pytest.mark.parametrize("texts", [
    ("-1+B", "-1+2*B"),  # constants -1 and -2
    ("A-B", "A-2*B"),  # coefficients -1 and -2
    ("1/A+B", "1/A**2+B"),  # exponents -1 and -2
    ("-1.0+B", "-2.0+B"),  # float constants
])
def test_numbers_minus_one_and_minus_two_give_different_digests(texts):
    # hash(-1) == hash(-2) in CPython: a digest taken straight from hash()
    # made these sums tie in the order of a product's factors, and the product
    # depended on the order it was built in (found by a random property run)
    from formac.core.canon import mul_seq

    a, b = (parse(t) for t in texts)
    c = sym("C")
    assert a.digest != b.digest
    assert mul_seq([a, b]) is mul_seq([b, a])
    assert mul_seq([a, b, c]) is mul_seq([c, b, a])


def test_functions_of_two_arguments():
    from formac import FormacEvalError

    assert parse("ATAN2(0, 1)") is parse("0")  # the registry's exact point
    # the point (2/3, 0) is on the positive axis: angle 0; (-1, 0) is at pi, not exact
    assert parse("ATAN2(0, 2/3)") is parse("0")
    assert str(parse("ATAN2(0, -1)")) == "ATAN2(0,-1)"
    assert parse("ATAN2(1.0, 1)") is parse("0.7853981633974483")  # a float folds: pi/4
    assert str(parse("ATAN2(-A, B)")) == "ATAN2(-A,B)"  # no parity: the branch cut
    assert str(parse("ATAN2(1, 2)")) == "ATAN2(1,2)"  # exact numbers stay exact
    with pytest.raises(FormacEvalError, match="ATAN2 takes 2 argument"):
        parse("ATAN2(A)")
    with pytest.raises(FormacEvalError, match="SIN takes 1 argument"):
        parse("SIN(A, B)")


# ---- numeric powers: one canonical form ----------------------------------------------

@pytest.mark.parametrize(("text", "expected"), [
    # an integer under a rational exponent: its prime factors, each to an exponent
    # in (0, 1), the rest in the coefficient.  8 = 2**3: 8**(1/2) = 2**(3/2) = 2*2**(1/2)
    ("8**(1/2)", "2*2**(1/2)"),
    ("(2**(1/2))**3", "2*2**(1/2)"),  # (2**(1/2))**3 = 2**(3/2), the same term
    ("4**(1/4)", "2**(1/2)"),  # 4**(1/4) = (2**2)**(1/4) = 2**(1/2)
    ("27**(1/2)/3**(1/2)", "3"),  # 27**(1/2) = 3*3**(1/2); over 3**(1/2): 3
    # 24 = 4*6: 24**(1/2) = 2*6**(1/2), plus 6**(1/2) is 3*6**(1/2)
    ("6**(1/2)+24**(1/2)", "3*6**(1/2)"),
    ("6**(1/2)", "2**(1/2)*3**(1/2)"),  # the primes are the bases: 6 is 2*3
    ("12**(1/2)*3**(1/2)", "6"),  # 2*3**(1/2) * 3**(1/2) = 2*3
    ("2**(-1/2)", "2**(1/2)/2"),  # exponents in (0, 1): denominators are rationalised
    ("2**(-3/2)*2", "2**(1/2)/2"),
    ("(2/3)**(1/2)", "6**(1/2)/3"),  # 2**(1/2)*3**(-1/2) = 2**(1/2)*3**(1/2)/3
    ("72**(5/6)", "12*2**(1/2)*3**(2/3)"),  # 2**(15/6)*3**(10/6) = 4*2**(1/2)*3*3**(2/3)
    ("(-4)**(1/2)", "2*(-1)**(1/2)"),  # principal values: (-4)**(1/2) = 2*(-1)**(1/2)
    ("(-1)**(1/2)*(-1)**(1/2)", "-1"),  # = (-1)**1
    ("(-1)**(3/2)", "-(-1)**(1/2)"),
    ("(10**400)**(1/2)", "10**200"),  # (no float holds 10**400: exact integer roots)
    # SQRT is the power 1/2, so it folds as powers do and derives as they do
    ("SQRT(64)", "8"),
    ("SQRT(2)*SQRT(2)", "2"),
    ("SQRT(8)", "2*2**(1/2)"),
    ("SQRT(X)", "X**(1/2)"),
    ("SQRT(X)**2", "X"),
    # functions of exact arguments fold where the value is exact
    ("ABS(-3)", "3"),
    ("ABS(-2/3)", "2/3"),
    ("ACOS(1)", "0"),
    # like bases with symbolic exponents: the exponents are added
    ("X**A*X**(4*A)", "X**(5*A)"),
    ("2**X*2**(2*X)", "2**(3*X)"),
    ("X**A*X**(-A)", "1"),
    ("(A+B)**N*(A+B)**M", "(A+B)**(M+N)"),
    ("(A*B)**N*(A*B)**(1-N)", "A*B"),  # the exponents add up to 1: (A*B)**1
    # a symbolic exponent's numeric part is split off, so the numeric powers of
    # a base are factors like any other: X**(1+A) is X*X**A
    ("X**(1+A)", "X*X**A"),
    ("X**(A-1)", "X**A/X"),
    ("X**(A+1/2)", "X**(1/2)*X**A"),
    ("2**(X+1)", "2*2**X"),
    ("2**(X+1/2)", "2**(1/2)*2**X"),
    ("(X*Y)**(N+1)", "X*Y*(X*Y)**N"),
    # and so the grouping of a product does not matter: (N+1) + (-N) + N
    ("((X*Y)**(N+1)*(X*Y)**(-N))*(X*Y)**N", "(X*Y)**(N+1)"),
    ("(3**(N+1)*3**(-N))*3**N", "3**(N+1)"),
    # a non-integer power of a product keeps an exponent in (0, 1), as radicals do
    ("(A*B)**(3/2)", "A*B*(A*B)**(1/2)"),
    ("(A*B)**(-1/2)", "(A*B)**(1/2)/(A*B)"),
    ("(A*B)**(1/2)*(A*B)**(1/3)", "(A*B)**(5/6)"),
    ("(A*B)**(2/3)*(A*B)**(2/3)", "A*B*(A*B)**(1/3)"),
    # a sum under a rational power gives up a positive content: 2*A+2*B = 2*(A+B)
    ("(2*A+2*B)**(1/2)", "2**(1/2)*(A+B)**(1/2)"),
    ("((2*A+2*B)*C)*(2*A+2*B)**(1/2)", "(2*A+2*B)*(C*(2*A+2*B)**(1/2))"),
])
def test_numeric_power_rule(text, expected):
    assert parse(text) is parse(expected)


@pytest.mark.parametrize(("text", "expected"), [
    # deliberately not done (see docs/canonical_forms.md): each pair is equal in
    # value, but two different terms
    ("4**X", "2**(2*X)"),  # a number under a symbolic exponent is not factorised
    ("6**X", "2**X*3**X"),
    ("(X**2)**(1/2)", "X"),  # |X|, not X: a power of a product stays whole
    ("(A*B)**(1/2)", "A**(1/2)*B**(1/2)"),  # not so for A, B < 0
    ("(4*X)**(1/2)", "2*X**(1/2)"),  # (true, but a power of a product stays whole)
    ("(X**A)**B", "X**(A*B)"),
    ("(-8)**(1/3)", "-2"),  # the principal value is 2*(-1)**(1/3), not the real root
    ("(-A-B)**(1/2)", "(-1)**(1/2)*(A+B)**(1/2)"),  # not so for A+B < 0 (principal values)
])
def test_what_is_not_merged(text, expected):
    assert parse(text) is not parse(expected)


def test_radicals_are_the_numbers_they_stand_for():
    # independent check of the forms above: floats of the printed pieces
    import cmath

    from formac import evaluate

    for text, value in [("8**(1/2)", 8**0.5), ("72**(5/6)", 72 ** (5 / 6)),
                        ("6**(1/2)+24**(1/2)", 6**0.5 + 24**0.5), ("(2/3)**(1/2)", (2 / 3)**0.5)]:
        assert evaluate(parse(text)) == pytest.approx(value, rel=1e-14)
    t = parse("(-4)**(1/2)")  # 2*(-1)**(1/2): the principal square root of -4 is 2i
    c, ((b, e),) = t.args
    assert c * cmath.exp(1j * cmath.pi * e) == pytest.approx(cmath.sqrt(-4))
    assert b is num(-1)

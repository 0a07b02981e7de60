"""The paper's own FORMAC examples ("Elements of the FORMAC Language"), worked
by hand, and the Appendix A operations on small inputs."""

import re
from fractions import Fraction

import pytest

from formac import (
    ChainRules,
    FormacEvalError,
    NotAKernelError,
    coeff,
    deriv,
    expand,
    highpow,
    lowpow,
    parse,
    replace,
    sym,
)

A, B, C, D, T = (sym(n) for n in "ABCDT")


def test_x1_stays_unexpanded():
    # LET(X1 = C*(A+B)**3): automatic simplification does not expand.
    x1 = parse("C*(A+B)**3")
    assert str(x1) == "C*(A+B)**3"
    assert x1 is C * (A + B) ** 3


def test_x2_expand():
    # (A+B)**3 = A**3 + 3A**2B + 3AB**2 + B**3 (binomial theorem), times C:
    # the paper prints X2 = 3CAB**2 + 3CA**2B + CA**3 + CB**3.
    x2 = expand(parse("C*(A+B)**3"))
    assert x2 is parse("3*C*A*B**2 + 3*C*A**2*B + C*A**3 + C*B**3")


def test_x3_coeff_of_c():
    # X3 = COEFF(X2, C) = 3AB**2 + 3A**2B + A**3 + B**3
    x2 = expand(parse("C*(A+B)**3"))
    assert coeff(x2, C) is parse("3*A*B**2 + 3*A**2*B + A**3 + B**3")


def test_coeff_of_a_powers():
    # In 3ABC**... the powers of A: A**3 C (n=3), 3A**2 B C (n=2), 3A B**2 C (n=1), B**3 C (n=0)
    x2 = expand(parse("C*(A+B)**3"))
    assert coeff(x2, A**2) is parse("3*B*C")
    assert coeff(x2, A) is parse("3*B**2*C")
    assert coeff(x2, A, 3) is C
    assert coeff(x2, A, 0) is parse("B**3*C")  # A**0 is 1 before COEFF sees it
    assert highpow(x2, A) == 3 and lowpow(x2, A) == 0
    assert highpow(x2, C) == 1 and lowpow(x2, C) == 1


def test_coeff_expands_first_never_silent_zero():
    # SymPy's ((A+B)**2).coeff(A) is 0; here COEFF works on the expanded form:
    # (A+B)**2 = A**2 + 2AB + B**2, so the coefficient of A is 2B.
    assert coeff(parse("(A+B)**2"), A) is parse("2*B")
    assert coeff(parse("C*(A+B)**3"), C) is expand(parse("(A+B)**3"))


def test_coeff_of_a_non_kernel_is_an_error():
    x2 = expand(parse("C*(A+B)**3"))
    for bad, kind in [("A+B", "a sum"), ("2", "a number"), ("A*B", "a product"),
                      ("2*A", "a multiple of a kernel power")]:
        with pytest.raises(NotAKernelError, match=f"got {kind}: {re.escape(bad)} "):
            coeff(x2, parse(bad))


def test_coeff_of_a_kernel_power_and_an_exponent_says_so():
    # COEFF(E, A**2, 0): A**2 is a kernel power, not "a product"; the message
    # names the kernel and the one exponent meant, (A**2)**0 = A**0
    x2 = expand(parse("C*(A+B)**3"))
    with pytest.raises(NotAKernelError, match=re.escape(
            "the second argument A**2 is a power of the kernel A, and an exponent 0 is given "
            "as well: give the kernel and one exponent, COEFF(E, A, 0)")):
        coeff(x2, parse("A**2"), 0)
    with pytest.raises(NotAKernelError, match=re.escape("COEFF(E, A, 3)")):
        coeff(x2, parse("A**(1/2)"), 6)


def test_x5_deriv_of_implicit_function():
    # d/dT (D T SIN(T) + Q.(T)) = D SIN(T) + D T COS(T) + Q(1).(T)
    x4 = parse("D*T*SIN(T)+Q.(T)")
    x5 = deriv(x4, T)
    assert x5 is parse("D*SIN(T)+D*T*COS(T)+Q(1).(T)")
    assert "Q(1).(T)" in str(x5)


def test_x6_diff_chain_names_the_derivative():
    # LET(DIFF(Q) = CHAIN(QDOT); X6 = DERIV(X4, T)): X6 = QDOT + D T COS(T) + D SIN(T)
    rules = ChainRules()
    rules.declare(sym("Q"), sym("QDOT"))
    x6 = deriv(parse("D*T*SIN(T)+Q.(T)"), T, rules=rules)
    assert x6 is parse("QDOT+D*T*COS(T)+D*SIN(T)")


def test_replace_derivative_kernel_by_an_atom():
    # X6 differs from X5 only by Q(1).(T) -> QDOT
    x5 = deriv(parse("D*T*SIN(T)+Q.(T)"), T)
    assert replace(x5, parse("Q(1).(T)"), sym("QDOT")) is parse("QDOT+D*T*COS(T)+D*SIN(T)")


def test_x7_replace_sin_cos():
    # X7 = REPLACE(X6, SIN(T), ST, COS(T), CT) = QDOT + ST D + CT D T
    x6 = parse("QDOT+D*T*COS(T)+D*SIN(T)")
    x7 = replace(x6, parse("SIN(T)"), sym("ST"), parse("COS(T)"), sym("CT"))
    assert x7 is parse("QDOT+ST*D+CT*D*T")


def test_replace_is_sequential():
    # The paper: each pair acts on the result of the previous one: A -> B, then B -> C.
    assert replace(parse("A+2*B"), A, B, B, C) is parse("3*C")
    # a swap written as two pairs is not a swap
    assert replace(parse("A-B"), A, B, B, A) is parse("0")


def test_replace_results_are_canonical_where_the_fast_rebuild_applies():
    # a number times a sum is distributed, however it arises (this was -(A+B))
    assert replace(parse("-X"), parse("X"), parse("A+B")) is parse("-A-B")
    assert replace(parse("-2*X"), parse("X"), parse("A+B")) is parse("-2*A-2*B")
    # a summand that becomes a number or a multiple joins the constant or its coefficient
    assert replace(parse("A*B+3*C+1"), B, parse("2/3")) is parse("1+2*A/3+3*C")
    assert replace(parse("A*B+3*C+1"), A, parse("3*C")) is parse("1+3*C+3*B*C")
    assert replace(parse("A*B+3*C+1"), A, parse("-3*C/B")) is parse("1")
    # a factor that becomes 0 makes the product 0, unless it is in a denominator
    assert replace(parse("X*Y+Z"), parse("X"), parse("0")) is parse("Z")
    with pytest.raises(FormacEvalError, match="negative power"):
        replace(parse("X/Y+Z"), parse("Y"), parse("0"))


def test_cq_cq_identity():
    # CQ*CQ is stored as CQ**2; the target is a power: the divisibility rule.
    cq2, one_minus = parse("CQ*CQ"), parse("1-SQ*SQ")
    assert replace(cq2, cq2, one_minus) is parse("1-SQ**2")
    # CQ**3 = CQ * CQ**2 -> CQ*(1-SQ**2); expanded: CQ - CQ*SQ**2
    r3 = replace(parse("CQ**3"), cq2, one_minus)
    assert r3 is parse("CQ*(1-SQ**2)")
    assert expand(r3) is parse("CQ-CQ*SQ**2")
    # CQ**5 = CQ * (CQ**2)**2 -> CQ*(1-SQ**2)**2
    assert replace(parse("CQ**5"), cq2, one_minus) is parse("CQ*(1-SQ**2)**2")
    # the notes' example: B CQ**3 SQ + A CQ**2 + CQ**4
    e = parse("B*CQ**3*SQ + A*CQ**2 + CQ**4")
    assert replace(e, cq2, one_minus) is parse(
        "B*CQ*SQ*(1-SQ**2) + A*(1-SQ**2) + (1-SQ**2)**2")
    # literal mode replaces only exact matches
    assert replace(parse("CQ**3+CQ**2"), cq2, one_minus, literal=True) is parse("CQ**3+1-SQ**2")


def test_replace_product_target_divisibility():
    # A**5*B**7*W with target A*B: divides out 5 times -> X**5 * B**2 * W
    e = parse("A**5*B**7*W")
    assert replace(e, parse("A*B"), sym("X")) is parse("X**5*B**2*W")


def test_replace_sum_target_literal_subsum():
    # 2A + 2B + C contains A+B with ratio 2 -> 2X + C; A + C does not contain it
    assert replace(parse("2*A+2*B+C"), parse("A+B"), sym("X")) is parse("2*X+C")
    assert replace(parse("A+C"), parse("A+B"), sym("X")) is parse("A+C")


def test_replace_errors():
    with pytest.raises(FormacEvalError, match="odd"):
        replace(A, B)
    with pytest.raises(FormacEvalError, match="number"):
        replace(A, parse("2"), B)


def test_exact_rationals():
    # 1/3 + 1/6 = 1/2, kept exact; floats only when the input has one
    assert parse("1/3+1/6").value == Fraction(1, 2)
    assert type(parse("A/2").args[0]) is Fraction
    assert type(parse("1./3.").value) is float
    big = parse("2**200/3")
    assert big.value == Fraction(2**200, 3)

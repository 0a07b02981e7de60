"""COEFF_LIST, REPLACE_ALL and the SumBuilder, worked by hand: many kernels
in one pass (also beyond what the Bloom masks can tell apart), many targets
at once, and a sum collected in place.  (Their properties over random terms
are in test_properties.py.)"""

from __future__ import annotations

import importlib

import pytest

from formac import ZERO, coeff, num, parse, replace, sym
from formac.core.canon import SumBuilder, add_seq
from formac.core.term import MASK_BITS
from formac.errors import FormacEvalError, NotAKernelError

coeff_module = importlib.import_module("formac.ops.coeff")
replace_module = importlib.import_module("formac.ops.replace")
coeff_list, coeff_list_entry = coeff_module.coeff_list, coeff_module.coeff_list_entry
replace_all = replace_module.replace_all

A, B, C, X = (sym(x) for x in "ABCX")


def ud(k: int):
    return sym("UD", (k,))


def test_coeff_list_of_a_product_not_expanded_yet():
    # (A+B+C)*(1+X): A and B have 1+X each, the rest is C+C*X
    cs, rest = coeff_list(parse("(A+B+C)*(1+X)"), [A, B])
    assert cs == [parse("1+X"), parse("1+X")]
    assert rest is parse("C+C*X")


def test_coeff_list_of_powers_and_of_a_term_with_two_kernels():
    # (A+B)**3 + A*B + B = A**3 + 3*A**2*B + 3*A*B**2 + B**3 + A*B + B
    e = parse("(A+B)**3 + A*B + B")
    cs, rest = coeff_list(e, [A, B, A**2, B**-1])
    assert cs == [parse("3*B**2+B"), parse("3*A**2+A+1"), parse("3*B"), ZERO]
    assert rest is ZERO  # every term holds A or B


def test_coeff_list_of_three_hundred_kernels():
    # more kernels than the masks have bits: the masks prove nothing, the table
    # of kernels still finds each one
    n = 300
    uds = [ud(k) for k in range(1, n + 1)]
    bits = 0
    for u in uds:
        bits |= u.mask
    assert bits.bit_count() >= MASK_BITS // 2  # (the path without the masks)
    e = add_seq([k * A * u for k, u in enumerate(uds, 1)] + [B * ud(1) * ud(2), C])
    cs, rest = coeff_list(e, uds)
    assert cs[0] is A + B * ud(2)
    assert cs[1] is 2 * A + B * ud(1)
    assert all(cs[k - 1] is k * A for k in range(3, n + 1))
    assert rest is C


def test_coeff_list_refuses_what_is_not_a_kernel():
    with pytest.raises(NotAKernelError, match="COEFF_LIST needs a kernel"):
        coeff_list(A, [A * B])


def test_coeff_list_entry_splits_once_for_all_its_parts(monkeypatch):
    e = parse("(A+B)*UD(1) + A*UD(2) + C")
    ks = (ud(1), ud(2))
    calls = []
    real = coeff_module.coeff_list
    monkeypatch.setattr(coeff_module, "coeff_list", lambda t, k: calls.append(1) or real(t, k))
    parts = [coeff_list_entry(e, i, ks) for i in (1, 2, 0, 1)]
    assert parts == [A + B, A, C, A + B]
    assert parts[:2] == [coeff(e, k) for k in ks]
    assert len(calls) <= 1  # (none when an earlier test left the split in the cache)
    with pytest.raises(FormacEvalError, match="the position 3 is not 0"):
        coeff_list_entry(e, 3, ks)


def test_replace_all_swaps_where_replace_does_not():
    e = parse("A+2*B")
    assert replace_all(e, A, B, B, A) is parse("2*A+B")
    assert replace(e, A, B, B, A) is parse("3*A")


def test_replace_all_replaces_the_outer_of_two_nested_targets():
    e = parse("SIN(A) + A*COS(A)")
    assert replace_all(e, parse("SIN(A)"), X, A, B) is parse("X + B*COS(B)")


def test_replace_all_matches_a_product_as_a_node():
    # no divisibility rule: A*B*C is another node, A*B is not divided out of it
    e = parse("A*B + A*B*C")
    assert replace_all(e, A * B, X, C, B) is parse("X + A*B**2")


def test_replace_all_of_many_kernels_by_zero():
    e = add_seq([ud(k) * sym("M", (k,)) for k in range(1, 201)] + [C])
    pairs = [x for k in range(1, 201) for x in (ud(k), 0)]
    assert replace_all(e, *pairs) is C
    assert replace_all(e) is e


def test_replace_all_errors():
    with pytest.raises(FormacEvalError, match="the target A is given two values, 1 and 2"):
        replace_all(X, A, 1, A, 2)
    with pytest.raises(FormacEvalError, match=r"a number \(2\) cannot be a target"):
        replace_all(X, 2, A)
    with pytest.raises(FormacEvalError, match="an odd number"):
        replace_all(X, A)


def test_a_sum_builder_collects_a_long_sum_in_place():
    parts = [parse(f"{k}*X({k % 7})*A") for k in range(1, 1000)] + [parse("3-X(1)*A"), C]
    b = SumBuilder()
    for p in parts:
        b.add(p)
    assert b.term() is add_seq(parts)
    b.add(C, -1)
    assert b.term() is add_seq(parts[:-1])


def test_coeff_list_of_three_hundred_kernels_keeps_every_kernel_free_atom():
    # beyond the masks every member is looked up in the table: C, D and SIN(A)
    # hold no UD(k), so all three are the rest, whatever their place in the sum
    n = 300
    uds = [ud(k) for k in range(1, n + 1)]
    s = parse("SIN(A)")
    e = add_seq([C, sym("D"), s] + [k * u for k, u in enumerate(uds, 1)])
    cs, rest = coeff_list(e, uds)
    assert rest is add_seq([C, sym("D"), s])
    assert all(cs[k - 1] is num(k) for k in range(1, n + 1))


def test_replace_all_with_its_arguments_in_one_sequence():
    # as a script gives them: [E, old1, new1, ...]; A and B swapped in A+2*B
    assert replace_module.replace_all_args([parse("A+2*B"), A, B, B, A]) is parse("2*A+B")


def test_replace_all_of_one_target():
    # one pair: A by B everywhere, inside SIN too; B*A is B**2
    assert replace_all(parse("SIN(A) + A*B + C"), A, B) is parse("SIN(B) + B**2 + C")
    # a pair whose target is its value is dropped, leaving the other one
    assert replace_all(parse("A + 2*C"), C, C, A, X) is parse("X + 2*C")


def test_replace_all_names_itself_in_its_errors():
    with pytest.raises(FormacEvalError, match=r"^REPLACE_ALL: the target A is given two values"):
        replace_all(X, A, 1, A, 2)
    with pytest.raises(FormacEvalError, match=r"^REPLACE_ALL needs pairs"):
        replace_all(X, A)


def test_a_sum_builder_collects_a_product_with_the_float_coefficient_1():
    # 1.0*A*B is the term A*B with the coefficient 1.0: A*B + 1.0*A*B = 2.0*A*B
    b = SumBuilder()
    b.add(A * B)
    b.add(parse("1.0*A*B"))
    assert b.term() is parse("2.0*A*B")

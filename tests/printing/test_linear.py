"""The one-line printer's memory of sums across calls (``_subtree_texts``).

A sum's text is remembered only when it cannot depend on the call it was
printed in; these tests print the same sum inside different terms, in both
orders, and compare with texts printed from empty caches.
"""

from __future__ import annotations

import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from formac import parse
from formac.core.canon import add, fn, impl, mul, num, sym
from formac.core.term import sweep
from formac.printing import linear as linear_module
from formac.printing.linear import linear

T = sym("T")
A, B, C = sym("A"), sym("B"), sym("C")


def forget_texts():
    """Empty the printer's caches (what every sweep does, without the sweep)."""
    for cache in (linear_module._subtree_texts, linear_module._name_texts,
                  linear_module._name_monomials):
        cache.clear()


def fresh_text(t):
    """``linear(t)`` from empty caches."""
    forget_texts()
    return linear(t)


def test_a_shared_sum_prints_the_same_inside_other_terms():
    s = add(A, mul(num(2), B), C)
    outer = [mul(s, B), add(mul(s, C), A), mul(s, s, A)]
    expected = [fresh_text(t) for t in outer]
    assert expected == ["B*(A+2*B+C)", "A+C*(A+2*B+C)", "A*(A+2*B+C)**2"]
    forget_texts()
    got = [linear(t) for t in outer]  # the sum's text is found the second and third time
    assert got == expected
    assert linear_module._subtree_texts[s] == "A+2*B+C"


def test_a_sum_whose_text_depends_on_the_whole_term_is_not_shared():
    # Q(1).(T) reads as the function Q(1) where Q is subscripted elsewhere in
    # the term: there it prints Q()(1).(T).  The same sum, two texts.
    s = add(impl(sym("Q"), [T], (1,)), A)
    plain, clashing = mul(s, B), mul(s, sym("Q", (2,)))
    for first, second in ((plain, clashing), (clashing, plain)):
        sweep()
        texts = {first: linear(first), second: linear(second)}
        assert texts[plain] == "B*(A+Q(1).(T))"
        assert texts[clashing] == "Q(2)*(A+Q()(1).(T))"
        for t, text in texts.items():
            assert parse(text) is t


def test_texts_printed_for_a_reader_that_knows_subscripted_names_are_not_shared():
    s = add(impl(sym("U", (3,)), [T]), A)
    t = mul(s, B)
    sweep()
    assert linear(t, subscripted={"U"}) == "B*(A+U(3).(T))"
    assert linear(t) == "B*(A+U(3)(0).(T))"  # the default: readable without knowing U
    assert linear(t, subscripted={"U"}) == "B*(A+U(3).(T))"


def _print_nest_seconds(depth: int, leaf: str) -> float:
    """Seconds ``linear`` takes on A+B*(A+B*(...(A+B*leaf))), ``depth`` levels (a fresh
    leaf each time, so that no text is remembered from an earlier call)."""
    t = sym(leaf)
    for _ in range(depth):
        t = add(A, mul(B, t))
    sweep()
    start = time.process_time()
    text = linear(t)
    elapsed = time.process_time() - start
    assert text == "A+B*(" * (depth - 1) + f"A+B*{leaf}" + ")" * (depth - 1)
    assert sum(map(len, linear_module._subtree_texts.values())) <= linear_module.REMEMBER_CHARS
    return elapsed


@pytest.mark.slow
def test_a_deep_nest_of_sums_prints_in_linear_time():
    # A+B*(A+B*(...)): each level's text holds the one below; remembering them
    # all would copy a growing text at every level (quadratic).  Four times the
    # depth costs about four times the time when linear, sixteen when quadratic:
    # the ratio of CPU times, the best of three in one process, hardly depends on the load.
    t_small = min(_print_nest_seconds(5_000, f"CS{k}") for k in range(3))
    t_large = min(_print_nest_seconds(20_000, f"CL{k}") for k in range(3))
    assert t_large / t_small < 10, (t_small, t_large)


_leaves = st.sampled_from([A, B, C, sym("X", (1, 2)), impl(sym("Q"), [T]),
                           impl(sym("Q"), [T], (1,)), sym("Q", (2,)), num(-3)])


def _grow(children):
    return st.one_of(
        st.lists(children, min_size=2, max_size=3).map(lambda xs: add(*xs)),
        st.lists(children, min_size=2, max_size=3).map(lambda xs: mul(*xs)),
        st.tuples(children, st.integers(-2, 3)).map(lambda p: p[0] ** num(p[1])),
    )


_terms = st.recursive(_leaves, _grow, max_leaves=12)


@settings(max_examples=200, deadline=None)
@given(st.lists(_terms, min_size=1, max_size=5))
def test_texts_with_remembered_sums_equal_texts_from_empty_caches(terms):
    expected = [fresh_text(t) for t in terms]
    forget_texts()
    linear(mul(*[fn("SIN", t) for t in terms]))  # remembers the sums of every term
    assert [linear(t) for t in terms] == expected
    assert [parse(text) for text in expected] == terms

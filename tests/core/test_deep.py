"""Terms nested 10**5 deep, and heavily shared DAGs.

Every kernel pass walks the term graph with an explicit stack, so depth is
limited by memory, not by Python's recursion limit.  The nest
``e(k+1) = A + SIN(e(k))``, ``e(0) = A``, 10**5 levels (2*10**5 nodes), is
built, printed (``A+SIN(A+SIN(...))``), expanded (to itself), differentiated
(sum and chain rules at every level) and evaluated, against the recurrences
its value and derivative obey, without RecursionError.  The chain
``x(k+1) = 1 + A*x(k)``, ``x(0) = A``, equal to
``A**(k+1) + A**(k-1) + ... + A + 1`` (the product rule at every level), is
evaluated and differentiated exactly, substituted, and read back by
:func:`formac.parse`, at depth 10**4 to keep the time down.

A DAG of 200 levels whose tree would have 2**200 leaves checks that DERIV,
EVAL and REPLACE do their work once per distinct subterm.

DERIV of a pure function nest ``SIN(SIN(...(A)))`` took time quadratic in
the depth (a kernel bug, fixed): its test compares the time at two depths in
one process, a ratio that a loaded machine does not change.  A dropped deep term must be freed
by one garbage collection (terms form no reference cycles).
"""

from __future__ import annotations

import gc
import math
import time
import weakref

import pytest

from formac import coeff, deriv, evaluate, expand, fn, node_count, parse, replace, sym
from formac.core import term as term_module
from formac.core.term import intern_table_size, sweep

DEPTH = 10**5
SMALL_DEPTH = 10**4

A, S, T = sym("A"), sym("S"), sym("T")


def build_nest(depth: int):
    e = A
    for _ in range(depth):
        e = A + fn("SIN", e)
    return e


def build_chain(depth: int):
    x = A
    for _ in range(depth):
        x = x * A + 1
    return x


@pytest.fixture(scope="module")
def nest():
    return build_nest(DEPTH)


def nest_values(a: float, depth: int) -> tuple[float, float]:
    """(e(depth), de/dA) by the recurrences e' = A + SIN(e), d' = 1 + COS(e)*d."""
    v, d = a, 1.0
    for _ in range(depth):
        v, d = a + math.sin(v), 1.0 + math.cos(v) * d
    return v, d


def chain_values(a: int, depth: int) -> tuple[int, int]:
    """(x(depth), dx/dA) by the recurrences x' = 1 + A*x, d' = x + A*d."""
    v, d = a, 1
    for _ in range(depth):
        v, d = 1 + a * v, v + a * d
    return v, d


# ---- the nest A+SIN(A+SIN(...)), 10**5 deep ------------------------------------------

@pytest.mark.slow
def test_nest_is_as_deep_as_built(nest):
    # a sum and a SIN per level, and A
    assert node_count(nest) == 2 * DEPTH + 1


@pytest.mark.slow
def test_nest_prints(nest):
    assert str(nest) == "A+SIN(" * DEPTH + "A" + ")" * DEPTH


@pytest.mark.slow
def test_nest_evaluates_and_differentiates(nest):
    v, d = nest_values(0.5, DEPTH)
    assert math.isclose(evaluate(nest, {A: 0.5}), v, rel_tol=1e-9)
    assert math.isclose(evaluate(deriv(nest, A), {A: 0.5}), d, rel_tol=1e-9)


@pytest.mark.slow
def test_nest_expands_to_itself(nest):
    # was quadratic in the depth (~35 s at 10**4) until 7627446
    assert expand(nest) is nest


# ---- the chain 1+A*(1+A*(...)), 10**4 deep -------------------------------------------

@pytest.mark.slow
def test_chain_prints_and_reads_back():
    x = build_chain(SMALL_DEPTH)
    text = str(x)
    assert text == "1+A*(" * (SMALL_DEPTH - 1) + "1+A**2" + ")" * (SMALL_DEPTH - 1)
    assert parse(text) is x
    e = build_nest(SMALL_DEPTH)
    assert parse(str(e)) is e


@pytest.mark.slow
def test_chain_evaluates_and_differentiates_exactly():
    x = build_chain(SMALL_DEPTH)
    d = deriv(x, A)
    for a in (1, -1, 2):
        v, dv = chain_values(a, SMALL_DEPTH)
        assert evaluate(x, {A: a}) == v
        assert evaluate(d, {A: a}) == dv


def test_chain_replaces():
    x = build_chain(SMALL_DEPTH)
    r = replace(x, A, T)
    assert str(r) == "1+T*(" * (SMALL_DEPTH - 1) + "1+T**2" + ")" * (SMALL_DEPTH - 1)
    assert replace(r, T, A) is x


# ---- a shared DAG --------------------------------------------------------------------

def test_shared_subterms_are_visited_once():
    # x(k+1) = SIN(x(k))*COS(x(k)) + A: 200 levels, 2**200 leaves as a tree
    levels = 200
    x = A
    for _ in range(levels):
        x = fn("SIN", x) * fn("COS", x) + A
    v, d = 0.3, 1.0
    for _ in range(levels):
        v, d = math.sin(v) * math.cos(v) + 0.3, math.cos(2 * v) * d + 1.0
    assert math.isclose(evaluate(x, {A: 0.3}), v, rel_tol=1e-9)
    assert math.isclose(evaluate(deriv(x, A), {A: 0.3}), d, rel_tol=1e-9)
    r = replace(x, A, S)
    assert math.isclose(evaluate(r, {S: 0.3}), v, rel_tol=1e-9)
    assert node_count(r) == node_count(x)


# ---- memory --------------------------------------------------------------------------

@pytest.mark.slow
def test_a_dropped_deep_term_is_freed_by_one_collection():
    b = sym("B")  # not shared with the module's fixtures
    gc.collect()
    before = intern_table_size()
    e = b
    for _ in range(100):
        e = b + b * fn("SIN", e)
    d = deriv(e, b)
    assert intern_table_size() > before + 300
    del d, e
    gc.collect()
    assert intern_table_size() <= before + 10


def test_a_dropped_term_is_freed_without_a_collection():
    # terms (and their caches) form no reference cycles: a sweep of the intern
    # table frees a dropped term with the garbage collector switched off
    b, c = sym("B"), sym("C")
    t = expand(b * c * fn("SIN", c))
    alive = weakref.ref(t)
    gc.disable()
    try:
        coeff(t, b)
        sweep()
        assert alive() is t  # held by ``t``: a sweep leaves it
        del t
        sweep()
        assert alive() is None
    finally:
        gc.enable()


def test_a_sweep_frees_a_dropped_chain_of_parents_and_children_at_once():
    b = sym("B_SWEEP")
    sweep()
    before = len(term_module._table)
    e = b
    for k in range(50):
        e = fn("SIN", e) * (b + k)
    assert len(term_module._table) > before + 100
    del e
    sweep()  # newest first: each freed parent frees its children in the same pass
    assert len(term_module._table) <= before + 1  # B_SWEEP itself, held by ``b``


def test_a_sweep_empties_the_term_caches_so_what_they_held_is_freed():
    b = sym("B_CACHE")
    sweep()
    before = len(term_module._table)
    c = sym("C_CACHE")
    e = replace(fn("SIN", b) * (b + 1) + fn("COS", b), b, c)
    assert e == fn("SIN", c) * (c + 1) + fn("COS", c)
    del e
    sweep()  # REPLACE's remembered substitutions go first, then the terms they held
    assert len(term_module._table) <= before + 2  # B_CACHE and C_CACHE
    cache = term_module.term_cache()
    cache["k"] = b
    sweep()
    assert cache == {}


def test_a_sized_term_cache_starts_again_past_its_limit_and_after_a_sweep():
    a, b, c = sym("A_SIZED"), sym("B_SIZED"), sym("C_SIZED")
    cache = term_module.term_cache(10)
    cache.put(a, "a", 6)
    cache.put(b, "b", 3)
    assert cache == {a: "a", b: "b"} and cache.held == 9
    cache.put(c, "c", 4)  # 13 units would be over 10: it starts again with c
    assert cache == {c: "c"} and cache.held == 4
    sweep()
    assert cache == {} and cache.held == 0
    cache.put(a, "a", 10)
    assert cache == {a: "a"} and cache.held == 10


# ---- kernel bug: quadratic time in the depth -----------------------------------------

def _deriv_seconds(depth: int, name: str) -> float:
    """Seconds DERIV takes on SIN(SIN(...(A)))) ``depth`` deep (a fresh atom each time, so
    that nothing is found interned from an earlier call)."""
    a = sym(name)
    e = a
    for _ in range(depth):
        e = fn("SIN", e)
    start = time.process_time()
    d = deriv(e, a)
    seconds = time.process_time() - start
    # the chain rule's product: one COS factor per level
    assert d.head == "MUL" and len(d.args[1]) == depth
    return seconds


def test_deriv_of_a_deep_function_nest_takes_linear_time():
    # was a kernel bug: each chain-rule step copied the growing product of COS
    # factors, ~70 s at depth 10**4.  Four times the depth costs about four
    # times the time when the work is linear and sixteen times when it is
    # quadratic; the ratio, the best of three in one process, does not depend
    # on how loaded the machine is (CPU time of this process), as a time limit would.
    small, large = 1000, 4000
    t_small = min(_deriv_seconds(small, f"DEEP_S{k}") for k in range(3))
    t_large = min(_deriv_seconds(large, f"DEEP_L{k}") for k in range(3))
    assert t_large / t_small < 9, (t_small, t_large)


def test_acyclic_pauses_the_cycle_collector_and_restores_it():
    from formac.core.term import acyclic

    @acyclic
    def state(fail=False):
        if fail:
            raise ValueError("boom")
        return gc.isenabled()

    assert gc.isenabled()
    assert state() is False and gc.isenabled()
    with pytest.raises(ValueError):
        state(fail=True)
    assert gc.isenabled()  # restored after an exception
    gc.disable()
    try:
        assert state() is False and not gc.isenabled()  # a paused collector stays paused
    finally:
        gc.enable()


def test_promoted_survivors_stay_collectable_and_a_callers_frozen_objects_frozen():
    from formac.core.term import promote_survivors

    class Node:
        pass

    def make_cycle():
        a, b = Node(), Node()
        a.other, b.other = b, a
        return weakref.ref(a)

    gc.collect()
    gc.disable()
    try:
        ref = make_cycle()  # garbage once make_cycle returns
        promote_survivors()
    finally:
        gc.enable()
    assert ref() is not None and gc.get_freeze_count() == 0
    gc.collect()  # a full collection still finds it
    assert ref() is None

    frozen = [Node()]
    gc.freeze()
    try:
        count = gc.get_freeze_count()
        assert count > 0
        promote_survivors()
        assert gc.get_freeze_count() == count  # the caller's freeze is untouched
    finally:
        gc.unfreeze()
    del frozen


def test_terms_form_no_reference_cycles():
    # what acyclic relies on: after building and dropping terms, the cycle
    # collector finds nothing of ours to free
    from formac import expand, parse

    gc.collect()
    gc.disable()
    try:
        e = expand(parse("(A+B*SIN(Q.(T))+C/D)**6*COS(X)"))
        del e
        sweep()
        assert gc.collect() == 0
    finally:
        gc.enable()

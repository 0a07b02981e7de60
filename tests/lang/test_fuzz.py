"""Fuzzing the parser and the interpreter with hypothesis.

Two sources of input: random streams of the language's tokens, and copies of
Appendix A with characters deleted, duplicated or swapped.  Whatever the
input, the only outcomes allowed are success and a
:class:`~formac.errors.FormacError` whose line and column lie inside the
input.  Every mutant is parsed; only a fraction is run (a full run of
Appendix A is ~1,600 statements), each with a step budget.

``FORMAC_FUZZ_EXAMPLES=N`` raises the number of examples (CI runs 2,000 of
each kind).
"""

from __future__ import annotations

import io
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from formac.errors import FormacError
from formac.lang.interp import Interpreter
from formac.lang.parser import parse_program
from tests.conftest import paper_file

EXAMPLES = int(os.environ.get("FORMAC_FUZZ_EXAMPLES", "2000"))
MAX_STEPS = 3000
SOURCE = "fuzz.formac"

FUZZ = settings(max_examples=EXAMPLES, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

TOKENS = [
    "LET", "(", ")", ";", "=", ",", ":", ".", "+", "-", "*", "/", "**", "DO", "TO", "BY", "END",
    "F_END", "F_FUNCTION", "F_PROCEDURE", "F_RETURN", "PROCEDURE", "OPTIONS", "MAIN",
    "PRINT_OUT", "PUNCH_F", "SAVE", "ATOMIZE", "PUT", "SKIP", "FORMAC_OPTIONS", "DIFF", "CHAIN",
    "EXPAND", "COEFF", "COEFF_LIST", "DERIV", "REPLACE", "REPLACE_ALL", "HIGHPOW", "LOWPOW", "NUM",
    "DEN", "EVAL", "SIN",
    "COS", "LOG", "J", "K", "S", "A", "B", "T", "Q", "U", "X", "SQUISH", "0", "1", "2", "7",
    "1.5", '"J"', '"K"', "/*", "*/", "'", "?",
]


def check(src: str, run: bool) -> None:
    """Parse (and maybe run) ``src``; any error must be located inside it."""
    try:
        program = parse_program(src, SOURCE)
        if run:
            with Interpreter(out=io.StringIO(), max_steps=MAX_STEPS) as it:
                it.run(program)
    except FormacError as e:
        lines = src.split("\n")
        assert e.source == SOURCE, e
        assert e.line is not None and 1 <= e.line <= len(lines), e
        assert 1 <= e.column <= len(lines[e.line - 1]) + 1, e


@pytest.mark.slow
@FUZZ
@given(st.lists(st.sampled_from(TOKENS), max_size=40), st.lists(st.sampled_from(" \n"),
                                                                  min_size=40, max_size=40))
def test_random_token_streams(tokens, blanks):
    src = "".join(t + b for t, b in zip(tokens, blanks, strict=False))
    check(src, run=True)


_APPENDIX: list[str] = []


def _appendix() -> str:
    if not _APPENDIX:
        _APPENDIX.append(paper_file("appendix_a.formac").read_text())
    return _APPENDIX[0]


def mutate(src: str, edits) -> str:
    """Apply ``(kind, where)`` edits: delete, duplicate or swap characters."""
    for kind, where in edits:
        if not src:
            break
        k = where % len(src)
        if kind == "delete":
            src = src[:k] + src[k + 1:]
        elif kind == "duplicate":
            src = src[:k] + src[k] + src[k:]
        elif k + 1 < len(src):
            src = src[:k] + src[k + 1] + src[k] + src[k + 2:]
    return src


_EDITS = st.lists(st.tuples(st.sampled_from(["delete", "duplicate", "swap"]),
                            st.integers(0, 10**6)), min_size=1, max_size=4)


@pytest.mark.slow
@FUZZ
@given(_EDITS)
def test_mutated_appendix_a(edits):
    # about one mutant in 40 is run as well as parsed (hypothesis favours small
    # and boundary integers, so the choice hashes the edit positions)
    run = sum(where * 7919 for _, where in edits) % 40 == 11
    check(mutate(_appendix(), edits), run=run)


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from(["delete", "duplicate", "swap"]))
def test_single_edits_near_the_statements_are_run(where, kind):
    # edits inside the code (not the comments), always run
    src = _appendix()
    start = src.index("ROTOR1: PROCEDURE")
    code = src[start:]
    check(src[:start] + mutate(code, [(kind, where)]), run=True)

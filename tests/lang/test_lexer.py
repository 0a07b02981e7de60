"""The tokenizer against a plain reference: the same alternation written in
its most obvious order (comments first, matched lazily).  The project's own
pattern is ordered for speed; both must cut every text the same way."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from formac.errors import FormacSyntaxError
from formac.lang.lexer import tokenize

REFERENCE = re.compile(
    r"""
    (?P<comment>/\*.*?\*/)
  | (?P<opencomment>/\*)
  | (?P<NAME>[A-Za-z_#@$][A-Za-z0-9_#@$]*)
  | (?P<REAL>(?:\d+\.(?!\()\d*|\.\d+)(?:[EeDd][+-]?\d+)?|\d+[EeDd][+-]?\d+)
  | (?P<INT>\d+)
  | (?P<STR>"[^"]*"|'[^']*')
  | (?P<OP>\*\*|[-+*/(),;=:.])
  | (?P<bad>\S)
    """,
    re.VERBOSE | re.DOTALL,
)


def reference(text: str):
    """(kind, text, pos) of every token, or the offset of the first bad one."""
    out = []
    for m in REFERENCE.finditer(text):
        kind = m.lastgroup
        if kind == "comment":
            continue
        if kind in ("opencomment", "bad") or (kind == "STR" and len(m.group()) < 2):
            return m.start()
        out.append((kind, m.group()[1:-1] if kind == "STR" else m.group(), m.start()))
    return out


@pytest.mark.slow
@settings(max_examples=3000, deadline=None)
@given(st.text(alphabet="AB1.2E+-*/()\"' ,;=:\n#$@_xD", max_size=30))
def test_tokens_agree_with_the_reference(text):
    want = reference(text)
    try:
        got = [(t.kind, t.text, t.pos) for t in tokenize(text)][:-1]  # without END
    except FormacSyntaxError as e:
        assert isinstance(want, int), (text, want)
        line = text.count("\n", 0, want) + 1
        assert (e.line, e.column) == (line, want - (text.rfind("\n", 0, want) + 1) + 1)
        return
    assert got == want


def test_comments_and_reals_by_hand():
    toks = [(t.kind, t.text) for t in tokenize("A/* x ** / y */+.5*B(1).(T)/2.E3/**/")]
    assert toks == [("NAME", "A"), ("OP", "+"), ("REAL", ".5"), ("OP", "*"), ("NAME", "B"),
                    ("OP", "("), ("INT", "1"), ("OP", ")"), ("OP", "."), ("OP", "("),
                    ("NAME", "T"), ("OP", ")"), ("OP", "/"), ("REAL", "2.E3"), ("END", "")]


def reference_subscripted_names(ts) -> set:
    """The names used with subscripts, found the plain way: match every '('
    with its ')' first, then look at each name followed by a group."""
    from formac.lang.names import CALLABLE_NAMES

    def op(t, text):
        return t.kind == "OP" and t.text == text

    close, simple, stack = {}, {}, []
    for j, tj in enumerate(ts):
        if op(tj, "("):
            stack.append(j)
            simple[j] = True
        elif op(tj, ")"):
            if stack:
                close[stack.pop()] = j
        elif stack and not (tj.kind == "INT" or op(tj, ",")):
            simple[stack[-1]] = False
    found, n = set(), len(ts)
    for k in range(n - 1):
        t = ts[k]
        j = close.get(k + 1)
        if t.kind != "NAME" or t.text in CALLABLE_NAMES or j is None or j + 1 >= n:
            continue
        after = ts[j + 1]
        if not simple[k + 1] or op(after, "(") or not (
                op(after, ".") and j + 2 < n and op(ts[j + 2], "(")):
            found.add(t.text)
    return found


@pytest.mark.slow
@settings(max_examples=3000, deadline=None)
@given(st.lists(st.sampled_from(["U", "SIN", "X", "(", ")", ",", "1", "J", ".", "*", "+",
                                 "T", "EXPAND", "2"]), max_size=16))
def test_subscripted_names_agree_with_the_reference(pieces):
    from formac.lang.expr import subscripted_names

    ts = tokenize(" ".join(pieces))
    assert subscripted_names(ts) == reference_subscripted_names(ts)


def test_blanks_before_tokens_and_at_the_end():
    # blanks are matched with the token after them; a long run of blanks at
    # the end (matched by nothing) is left out, not tried once per blank
    toks = tokenize("  A \n\t B" + " \n" * 100_000)
    assert [(t.kind, t.text, t.pos) for t in toks] == [
        ("NAME", "A", 2), ("NAME", "B", 7), ("END", "", 200_008)]


def test_tokens_compare_and_hash_by_their_fields():
    from formac.lang.lexer import Token

    a, b = tokenize("X1 = 2;")[:2]
    assert (a.kind, a.text, a.pos, a.value) == ("NAME", "X1", 0, None)
    assert a == Token("NAME", "X1", 0) and hash(a) == hash(Token("NAME", "X1", 0))
    assert a != Token("NAME", "X1", 1) and a != b and a != ("NAME", "X1", 0, None)
    assert tokenize("X1 = 2;")[2] == Token("INT", "2", 5, 2)
    assert repr(a) == "Token('NAME', 'X1', 0, None)"

"""Tokens of the PL/I-FORMAC subset, and the one error factory.

Every syntax error goes through :func:`syntax_error`, which turns a character
offset into ``line L, column C`` (tomllib's ``suffixed_err`` habit), so
positions are reported the same way everywhere.
"""

from __future__ import annotations

import re

from formac.errors import FormacSyntaxError

__all__ = ["Token", "line_at", "line_col", "syntax_error", "tokenize"]


class Token:
    """One token: ``kind`` (NAME, INT, REAL, STR, OP, END), its ``text``, the
    offset ``pos`` where it starts, and the ``value`` of a number or string.
    (A slots class: the parser reads these fields thousands of times, and a
    slot is quicker to read than a named tuple's field.)"""

    __slots__ = ("kind", "pos", "text", "value")

    def __init__(self, kind: str, text: str, pos: int, value: object = None) -> None:
        self.kind = kind
        self.text = text
        self.pos = pos
        self.value = value

    def __repr__(self) -> str:
        return f"Token({self.kind!r}, {self.text!r}, {self.pos!r}, {self.value!r})"

    def _fields(self) -> tuple:
        return (self.kind, self.text, self.pos, self.value)

    def __eq__(self, other) -> bool:
        if type(other) is not Token:
            return NotImplemented
        return self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash(self._fields())


def line_col(src: str, pos: int) -> tuple[int, int]:
    """1-based line and column of offset ``pos`` in ``src``."""
    pos = max(0, min(pos, len(src)))
    line = src.count("\n", 0, pos) + 1
    col = pos - (src.rfind("\n", 0, pos) + 1) + 1
    return line, col


def line_at(src: str, pos: int) -> str:
    """The line of ``src`` that holds offset ``pos`` (without its newline)."""
    pos = max(0, min(pos, len(src)))
    start = src.rfind("\n", 0, pos) + 1
    end = src.find("\n", pos)
    return src[start:] if end < 0 else src[start:end]


def syntax_error(src: str, pos: int, msg: str, source: str | None = None) -> FormacSyntaxError:
    """The project's syntax error, pointing at ``pos`` of ``src``."""
    line, col = line_col(src, pos)
    return FormacSyntaxError(msg, source=source, line=line, column=col, text=line_at(src, pos))


# Names come first (the commonest token); tokenize() knows the groups NAME, OP,
# comment and INT by their numbers 1, 2, 3 and 6.  An operator "/" or "." must not
# take the start of a comment "/*" or of a real ".5"; a comment is matched
# without a lazy quantifier (the unrolled C-comment pattern).
_TOKEN = re.compile(
    r"""
    \s*  # blanks before the token are part of its match (one search step, not one per blank)
    (?:(?P<NAME>[A-Za-z_#@$][A-Za-z0-9_#@$]*)
  | (?P<OP>\*\*|[-+*(),;=:]|/(?!\*)|\.(?!\d))
  | (?P<comment>/\*[^*]*\*+(?:[^/*][^*]*\*+)*/)
  | (?P<opencomment>/\*)
  | (?P<REAL>(?:\d+\.(?!\()\d*|\.\d+)(?:[EeDd][+-]?\d+)?|\d+[EeDd][+-]?\d+)
  | (?P<INT>\d+)
  | (?P<STR>"[^"]*"|'[^']*')
  | (?P<bad>\S))
    """,
    re.VERBOSE | re.DOTALL,
)
# (tokenize() relies on these numbers)
assert [_TOKEN.groupindex[k] for k in ("NAME", "OP", "comment", "INT")] == [1, 2, 3, 6]


def tokenize(src: str, source: str | None = None) -> list[Token]:
    """Split ``src`` into tokens; comments ``/* ... */`` and blanks are dropped."""
    out: list[Token] = []
    append = out.append
    new = object.__new__  # a Token made without a call of __init__ (the commonest ones)
    # (trailing blanks are left out: a match there would fail once per blank)
    for m in _TOKEN.finditer(src, 0, len(src.rstrip())):
        g = m.lastindex  # (a number is quicker to get than the group's name)
        if g <= 2:  # a name or an operator
            t = new(Token)
            t.kind = "NAME" if g == 1 else "OP"
            t.text = m[g]
            t.pos = m.start(g)
            t.value = None
            append(t)
            continue
        if g == 3:  # a comment
            continue
        if g == 6:
            text = m[g]
            append(Token("INT", text, m.start(g), int(text)))
            continue
        kind = m.lastgroup
        i = m.start(g)
        if kind == "REAL":
            text = m[g]
            append(Token("REAL", text, i, float(text.replace("D", "E").replace("d", "e"))))
        elif kind == "STR":
            append(Token("STR", m[g][1:-1], i, m[g][1:-1]))
        elif kind == "opencomment":
            raise syntax_error(src, i, "comment '/*' is never closed by '*/'", source)
        else:
            c = src[i]
            if c == '"' or c == "'":
                raise syntax_error(src, i, f"string starting with {c} is never closed", source)
            raise syntax_error(src, i, f"unexpected character {c!r}", source)
    append(Token("END", "", len(src)))
    return out

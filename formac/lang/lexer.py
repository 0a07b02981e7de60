"""Tokens of the PL/I-FORMAC subset, and the one error factory.

Every syntax error goes through :func:`syntax_error`, which turns a character
offset into ``line L, column C`` (tomllib's ``suffixed_err`` habit), so
positions are reported the same way everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

from formac.errors import FormacSyntaxError

__all__ = ["Token", "line_col", "syntax_error", "tokenize"]

NAME_START = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_#@$")
NAME_CHARS = NAME_START | frozenset("0123456789")
DIGITS = frozenset("0123456789")
WS = frozenset(" \t\r\n\f\v")
PUNCT = frozenset("+-*/(),;=:.")


@dataclass(frozen=True, slots=True)
class Token:
    kind: str  # NAME, INT, REAL, STR, OP, END
    text: str
    pos: int
    value: object = None


def line_col(src: str, pos: int) -> tuple[int, int]:
    """1-based line and column of offset ``pos`` in ``src``."""
    pos = max(0, min(pos, len(src)))
    line = src.count("\n", 0, pos) + 1
    col = pos - (src.rfind("\n", 0, pos) + 1) + 1
    return line, col


def syntax_error(src: str, pos: int, msg: str, source: str | None = None) -> FormacSyntaxError:
    """The project's syntax error, pointing at ``pos`` of ``src``."""
    line, col = line_col(src, pos)
    return FormacSyntaxError(msg, source=source, line=line, column=col)


def _number(src: str, i: int) -> tuple[int, Token]:
    start = i
    n = len(src)
    is_real = False
    while i < n and src[i] in DIGITS:
        i += 1
    if i < n and src[i] == "." and not (i + 1 < n and src[i + 1] == "("):
        # "1." and "1.5" are reals; "Q.(" never starts with a digit
        is_real = True
        i += 1
        while i < n and src[i] in DIGITS:
            i += 1
    if i < n and src[i] in "EeDd":
        j = i + 1
        if j < n and src[j] in "+-":
            j += 1
        if j < n and src[j] in DIGITS:
            is_real = True
            i = j
            while i < n and src[i] in DIGITS:
                i += 1
    text = src[start:i]
    if text == ".":
        raise syntax_error(src, start, "expected a digit after '.'")
    if is_real:
        value = float(text.replace("D", "E").replace("d", "e"))
        return i, Token("REAL", text, start, value)
    return i, Token("INT", text, start, int(text))


def tokenize(src: str, source: str | None = None) -> list[Token]:
    """Split ``src`` into tokens; comments ``/* ... */`` and blanks are dropped."""
    out: list[Token] = []
    i = 0
    n = len(src)
    try:
        while i < n:
            c = src[i]
            if c in WS:
                i += 1
            elif c == "/" and src.startswith("/*", i):
                end = src.find("*/", i + 2)
                if end < 0:
                    raise syntax_error(src, i, "comment '/*' is never closed by '*/'", source)
                i = end + 2
            elif c in NAME_START:
                j = i + 1
                while j < n and src[j] in NAME_CHARS:
                    j += 1
                out.append(Token("NAME", src[i:j], i))
                i = j
            elif c in DIGITS or (c == "." and i + 1 < n and src[i + 1] in DIGITS):
                i, tok = _number(src, i)
                out.append(tok)
            elif c == '"' or c == "'":
                end = src.find(c, i + 1)
                if end < 0:
                    raise syntax_error(src, i, f"string starting with {c} is never closed", source)
                out.append(Token("STR", src[i + 1 : end], i, src[i + 1 : end]))
                i = end + 1
            elif c == "*" and src.startswith("**", i):
                out.append(Token("OP", "**", i))
                i += 2
            elif c in PUNCT:
                out.append(Token("OP", c, i))
                i += 1
            else:
                raise syntax_error(src, i, f"unexpected character {c!r}", source)
    except FormacSyntaxError as e:
        if e.source is None and source is not None:
            raise e.located(source, e.line, e.column) from None
        raise
    out.append(Token("END", "", n))
    return out

"""The 2-D PRINT_OUT layout of the paper: exponents raised, products by blanks.

Levinson (1977) shows PRINT_OUT(X7) as ``X7 = QDOT + ST D + CT D T``: implied
multiplication is a blank, and FORMAC "edited" expressions for reading, with
exponents on the line above.  This module owns that layout::

    >>> from formac import parse
    >>> print("\\n".join(render("X2", parse("3*A*B**2*C+C*A**3"))))
             2      3
    X2 = 3A B  C + A  C

Rules:

* a product is its factors separated by blanks; an integer coefficient is
  written against a following name (``3A``), any other with a blank;
* an exponent (and the derivative order of an implicit function,
  ``Q(1).(T)`` -> ``(1)`` raised over ``Q``) is written on the line above,
  just after its base; a symbolic exponent is raised in its one-line form;
* negative powers and rational coefficients go to a denominator after ``/``
  (``3A/(4 B)``); sums and negative factors are parenthesised;
* a value wider than ``width`` is broken only between the terms of a sum
  (at any depth, never inside a function argument), the ``+``/``-`` starting
  the continuation line, which is indented under the value.  Only a product
  that is by itself wider than a line is broken between factors.

The layout walks the term with an explicit stack (no recursion on depth) and
depends only on the canonical term, so output is byte-identical across runs.
"""

from __future__ import annotations

from fractions import Fraction

from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term
from formac.printing.linear import linear, number_text, split_product, sym_text

__all__ = ["DEFAULT_WIDTH", "render"]

DEFAULT_WIDTH = 72

_TOP, _FACTOR, _BASE = 0, 1, 2


class _Sup:
    """Text raised onto the line above, after the preceding text."""

    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text


class _Sep:
    """A place the line may break: ``level`` 1 between terms, 2 between
    factors; ``depth`` counts the parentheses around it."""

    __slots__ = ("depth", "level", "text")

    def __init__(self, text: str, level: int, depth: int) -> None:
        self.text = text
        self.level = level
        self.depth = depth


def _sep(text: str, level: int, brk):
    """A break point if ``brk`` (the parenthesis depth, or None where no
    break is allowed), else plain text."""
    return text if brk is None else _Sep(text, level, brk)


def _needs_parens(t: Term, ctx: int) -> bool:
    if ctx == _TOP:
        return False
    h = t.head
    if h is SYM or h is FN or h is IMPL:
        return False
    if h is NUM:
        v = t.args[0]
        if ctx == _BASE:
            return v < 0 or type(v) is not int
        return v < 0 or type(v) is Fraction
    if h is ADD:
        return True
    if h is POW:
        return ctx != _FACTOR
    # MUL
    if ctx == _FACTOR:
        return t.args[0] < 0 or any(e < 0 for _, e in t.args[1]) or type(t.args[0]) is Fraction
    return True


def _exp_text(e) -> str:
    return number_text(e)


def _factor(b: Term, e, brk) -> list:
    if e == 1 and type(e) is int:
        return [(b, _FACTOR, brk)]
    return [(b, _BASE, brk), _Sup(_exp_text(e))]


def _product(coeff, pairs, brk) -> tuple[bool, list]:
    """(negative, pieces) of ``coeff * prod(b**e)`` printed as a magnitude."""
    negative, cnum, cden, numer, denom = split_product(coeff, pairs)
    items: list = []
    if cnum != 1 or type(cnum) is float or not numer:
        items.append(number_text(cnum))
    for k, (b, e) in enumerate(numer):
        if k == 0 and items:
            if not (type(cnum) is int and b.head in (SYM, FN, IMPL)):
                items.append(_sep(" ", 2, brk))
        elif k:
            items.append(_sep(" ", 2, brk))
        items.extend(_factor(b, e, brk))
    nden = len(denom) + (cden != 1)
    if nden:
        items.append("/")
        if nden > 1:
            items.append("(")
        first = True
        if cden != 1:
            items.append(str(cden))
            first = False
        for b, e in denom:
            if not first:
                items.append(" ")
            first = False
            items.extend(_factor(b, e, None) if nden > 1 else [(b, _BASE, None)] + (
                [_Sup(_exp_text(e))] if e != 1 else []))
        if nden > 1:
            items.append(")")
    return negative, items


def _items(t: Term, brk, subscripted) -> list:
    """The pieces of ``t``: strings, raised text, break points and sub-terms."""
    h = t.head
    a = t.args
    if h is NUM:
        return [number_text(a[0])]
    if h is SYM:
        return [sym_text(a[0], a[1])]
    if h is FN:
        items: list = [a[0] + "("]
        for i, x in enumerate(a[1:]):
            if i:
                items.append(",")
            items.append((x, _TOP, None))
        items.append(")")
        return items
    if h is IMPL:
        base, orders = a[0], a[1]
        items = [sym_text(*base.args)]
        if any(orders):
            items.append(_Sup("(" + ",".join(map(str, orders)) + ")"))
        items.append(".(")
        for i, x in enumerate(a[2:]):
            if i:
                items.append(",")
            items.append((x, _TOP, None))
        items.append(")")
        return items
    if h is POW:
        return [(a[0], _BASE, brk), _Sup(linear(a[1], subscripted))]
    if h is MUL:
        negative, items = _product(a[0], a[1], brk)
        return (["-"] if negative else []) + items
    # ADD
    items = []
    if a[0] != 0:
        items.append(number_text(a[0]))
    for x, c in a[1]:
        pairs = x.args[1] if x.head is MUL else ((x, 1),)
        negative, sub = _product(c, pairs, brk)
        if items:
            items.append(_sep(" - " if negative else " + ", 1, brk))
        elif negative:
            items.append("-")
        items.extend(sub)
    return items


def _pieces(t: Term, subscripted) -> list:
    """Flatten ``t`` into strings, :class:`_Sup` and :class:`_Sep` (explicit stack).

    ``brk`` of a stack entry is the parenthesis depth where line breaks are
    allowed, or None inside function arguments, where they are not.
    """
    out: list = []
    stack: list = [(t, _TOP, 0)]
    while stack:
        item = stack.pop()
        if type(item) is not tuple:
            out.append(item)
            continue
        x, ctx, brk = item
        parens = _needs_parens(x, ctx)
        if parens:
            stack.append(")")
            if brk is not None:
                brk += 1
        for piece in reversed(_items(x, brk, subscripted)):
            if type(piece) is tuple and piece[2] is not None:
                piece = (piece[0], piece[1], brk)
            stack.append(piece)
        if parens:
            stack.append("(")
    return out


def _entries(pieces: list) -> list:
    """Group pieces into unbreakable words: ``[(sep_text, level, cells)]``,
    each cell ``[text, raised]``."""
    entries: list = []
    sep, level, depth, cells = "", 0, 0, []
    for p in pieces:
        if type(p) is _Sep:
            entries.append((sep, level, depth, cells))
            sep, level, depth, cells = p.text, p.level, p.depth, []
        elif type(p) is _Sup:
            if not cells:
                cells.append(["", ""])
            cells[-1][1] += p.text
        elif cells and not cells[-1][1]:
            cells[-1][0] += p
        else:
            cells.append([p, ""])
    entries.append((sep, level, depth, cells))
    return entries


def _width(entry, first: bool) -> int:
    sep, _, _, cells = entry
    return len(sep.lstrip() if first else sep) + sum(len(a) + len(b) for a, b in cells)


def _draw(indent: int, entries: list) -> list[str]:
    top: list[str] = [" " * indent]
    main: list[str] = [" " * indent]
    for k, (sep, _, _, cells) in enumerate(entries):
        s = sep.lstrip() if k == 0 else sep
        main.append(s)
        top.append(" " * len(s))
        for text, raised in cells:
            main.append(text + " " * len(raised))
            top.append(" " * len(text) + raised)
    upper = "".join(top).rstrip()
    lower = "".join(main).rstrip()
    return [upper, lower] if upper else [lower]


def _break(entries: list, s: int, e: int, used: list, width: int) -> int:
    """Where to end a line holding ``entries[s:e]`` (entry ``e`` does not fit):
    before a term, the least parenthesised one in the line's second half (the
    latest of those), else the latest term; between factors only if the line
    holds no term boundary."""
    terms = [k for k in range(s + 1, e + 1) if entries[k][1] == 1]
    if not terms:
        return e
    late = [k for k in terms if used[k - 1 - s] >= width // 2]
    if not late:
        return terms[-1]
    return min(late, key=lambda k: (entries[k][2], -k))


def render(label: str | None, value: Term | None, width: int = DEFAULT_WIDTH,
           subscripted=frozenset()) -> list[str]:
    """The printed lines of ``label = value`` (or of ``value`` alone).

    Parameters
    ----------
    label : str or None
        The name printed before ``=`` (``"X(1,1)"``); None prints the value only.
    value : Term or None
        The value; None prints ``label =`` alone (an ATOMIZEd name, whose
        value the paper shows as a null string).
    width : int
        The line width; lines are broken between terms to fit.
    subscripted : set of str
        Names known to be subscripted (for the one-line form of exponents).

    Returns
    -------
    list of str
        Exponent lines and main lines, in print order, without newlines.
    """
    prefix = "" if label is None else f"{label} = "
    if value is None:
        return [prefix.rstrip()]
    entries = _entries([prefix, *_pieces(value, subscripted)])
    indent = len(prefix) if len(prefix) <= width // 3 else 4
    lines: list[str] = []
    s, n = 0, len(entries)
    while s < n:
        ind = 0 if s == 0 else indent
        used = [ind + _width(entries[s], True)]  # width up to and including entry s + j
        e = s + 1
        while e < n and used[-1] + _width(entries[e], False) <= width:
            used.append(used[-1] + _width(entries[e], False))
            e += 1
        b = n if e == n else _break(entries, s, e, used, width)
        lines.extend(_draw(ind, entries[s:b]))
        s = b
    return lines

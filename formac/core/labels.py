"""Labels: the one-line text of a name, ``"MB"``, ``"BETA(1)"``, ``"X(1,2)"``.

A model, a deck and a result name their quantities by label.  :func:`split`
reads one into its base name and subscripts, :func:`name_of` into the
name's Term; nothing else is read here (an expression is the parser's job,
:mod:`formac.lang`).
"""

from __future__ import annotations

import re

from formac.core.canon import sym
from formac.core.term import Term

__all__ = ["name_of", "split"]

_LABEL = re.compile(r"\s*([A-Za-z_$#@][A-Za-z0-9_$#@]*)\s*(?:\(\s*(-?\d+(?:\s*,\s*-?\d+)*)\s*\))?"
                    r"\s*\Z")


def split(label: str) -> tuple[str, tuple[int, ...]]:
    """``"BETA(1)"`` -> ``("BETA", (1,))``; ``"MB"`` -> ``("MB", ())``; anything
    else is its own base with no subscripts."""
    m = _LABEL.match(label)
    if not m:
        return label, ()
    idx = tuple(int(i) for i in m.group(2).split(",")) if m.group(2) else ()
    return m.group(1), idx


def name_of(label: str) -> Term:
    """The name a label spells (``"X(1,2)"`` -> the Term ``X(1,2)``); a
    ValueError for text that is no name (an expression, an implicit
    function: give those as Terms)."""
    m = _LABEL.match(label)
    if not m:
        raise ValueError(f"{label!r} is no name (NAME or NAME(i, ...)); give other leaves "
                         "as Terms")
    return sym(*split(label))

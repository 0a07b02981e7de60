"""EVAL: the numeric value of a term, given values for its names.

Exact wherever the value is exact: with ``int``/``Fraction`` values the
result is an exact ``int`` or ``Fraction`` unless a function has an
irrational value there (``COS(X)`` at ``X = 0`` is 1, at ``X = 1`` a float) or
a power is irrational (``X**(1/2)`` at 4 is 2, at 2 a float).  Floats in the
term or the values give a ``float``.  The walk visits each distinct subterm
once (the DAG), so deep and heavily shared terms are cheap.
"""

from __future__ import annotations

import math
from fractions import Fraction

from formac.core import numbers
from formac.core.functions import spec
from formac.core.graph import postorder
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term
from formac.errors import FormacEvalError

__all__ = ["evaluate"]


def _pow(b, e):
    r = numbers.power(b, e) if type(e) is not float else None
    if r is not None:
        return r
    try:
        v = float(b) ** float(e)
    except ZeroDivisionError:
        raise FormacEvalError("EVAL: 0 raised to a negative power") from None
    except OverflowError:
        raise FormacEvalError(f"EVAL: ({b})**({e}) is too large for a float") from None
    if isinstance(v, complex):
        raise FormacEvalError(f"EVAL: ({b})**({e}) is not real")
    return v


def _function(sp, xs: list):
    """A function's value at numbers: exact where it is exact (COS(0) is 1,
    not 1.0) and no float is among them, else its float implementation."""
    if not any(type(x) is float for x in xs):
        v = sp.exact(xs[0] if len(xs) == 1 else tuple(xs))
        if v is not None:
            return v
    return sp.at_floats(xs)


def _key(k):
    if type(k) is str:
        from formac.core.canon import sym

        return sym(k)
    return k


def evaluate(t: Term, values=None, exact: bool = True):
    """EVAL(t, values): ``values`` maps names (Terms or strings like ``"MR"``)
    and implicit functions to numbers.  ``exact=False`` computes in floats."""
    vals = {_key(k): v for k, v in (values or {}).items()}
    memo: dict[Term, object] = {}
    # a node with a given value (an implicit function, say) is not entered
    for node in postorder(t, lambda n: n not in vals):
        h = node.head
        a = node.args
        if h is NUM:
            v = a[0]
        elif node in vals:
            v = vals[node]
        elif h is SYM or h is IMPL:
            if node not in vals:
                raise FormacEvalError(f"EVAL: no value given for {node}")
            v = vals[node]
        elif h is ADD:
            v = a[0]
            for x, c in a[1]:
                v = v + c * memo[x]
        elif h is MUL:
            v = a[0]
            for b, e in a[1]:
                v = v * _pow(memo[b], e)
        elif h is POW:
            v = _pow(memo[a[0]], memo[a[1]])
        elif h is FN:
            v = _function(spec(a[0]), [memo[x] for x in a[1:]])
        else:  # pragma: no cover
            raise AssertionError(h)
        if not exact and type(v) is not float:
            v = float(v)
        elif type(v) is Fraction and v.denominator == 1:
            v = v.numerator
        memo[node] = v
    r = memo[t]
    if type(r) is float and not math.isfinite(r):
        raise FormacEvalError(f"EVAL: the value is not finite ({r})")
    return r

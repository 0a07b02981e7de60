"""EVAL: the numeric value of a term, given values for its names.

Exact when it can be: with ``int``/``Fraction`` values and no function
references the result is an exact ``int`` or ``Fraction``.  Functions, floats
and irrational powers give a ``float``.  The walk visits each distinct subterm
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
    if isinstance(v, complex):
        raise FormacEvalError(f"EVAL: ({b})**({e}) is not real")
    return v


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
            v = spec(a[0]).fl(*[float(memo[x]) for x in a[1:]])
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

"""EXPAND: full distribution into a sum of monomials over kernels.

Products of sums and non-negative integer powers of sums are multiplied out
(powers by the multinomial theorem), like terms are collected, and function and
implicit-function arguments are expanded too: ``SIN(A*(B+C))`` becomes
``SIN(A*B+A*C)``.  Negative and fractional powers of sums are not expanded:
the expanded sum becomes a kernel (``(A+B)**-1`` stays a factor), which is
numerator-level expansion as in FORMAC; only the whole part of a fractional
power of 1 or more is multiplied out (``(A+B)**(3/2)`` is
``A*(A+B)**(1/2)+B*(A+B)**(1/2)``), and powers of one sum kernel that meet
in a product add up (``(A+B)**(1/2)`` squared is ``A+B``).
"""

from __future__ import annotations

from formac.core.term import Term, acyclic, mark_expanded
from formac.ops.poly import PolyContext

__all__ = ["expand"]


@acyclic
def expand(t: Term) -> Term:
    """EXPAND(t).

    >>> from formac import parse
    >>> str(expand(parse("(A+B)**3*C")))
    '3*A*B**2*C+3*A**2*B*C+A**3*C+B**3*C'
    """
    if t._xp:
        return t
    ctx = PolyContext()
    r = ctx.to_term(ctx.expand_poly(t))
    mark_expanded(r)
    return r

"""The kernel: terms, canonical order and simplification, graph walks.

It knows nothing of the script language, the printers or numpy.
:func:`check_canonical` checks a term's invariants (set
``FORMAC_CHECK_CANONICAL=1`` to check every new term as it is made).
"""

from formac.core.canon import (
    ONE,
    ZERO,
    add,
    div,
    fn,
    impl,
    mul,
    neg,
    num,
    power,
    sub,
    sym,
)
from formac.core.check import NotCanonicalError, check_canonical, check_tree
from formac.core.term import Term

__all__ = ["ONE", "ZERO", "NotCanonicalError", "Term", "add", "check_canonical", "check_tree",
           "div", "fn", "impl", "mul", "neg", "num", "power", "sub", "sym"]

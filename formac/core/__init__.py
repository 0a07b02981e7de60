"""The kernel: terms, canonical order and simplification, graph walks.

It knows nothing of the script language, the printers or numpy.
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
from formac.core.term import Term

__all__ = ["ONE", "ZERO", "Term", "add", "div", "fn", "impl", "mul", "neg", "num", "power",
           "sub", "sym"]

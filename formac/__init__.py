"""formac: a FORMAC-like term-rewriting engine.

>>> from formac import parse, expand, coeff
>>> e = parse("C*(A+B)**3")
>>> str(coeff(expand(e), parse("C")))
'3*A*B**2+3*A**2*B+A**3+B**3'
"""

from formac.core import _hooks
from formac.core.canon import ONE, ZERO, add, div, fn, impl, mul, neg, num, power, sub, sym
from formac.core.graph import node_count, postorder
from formac.core.term import Term
from formac.errors import (
    FormacError,
    FormacEvalError,
    FormacSyntaxError,
    FormacZeroDivisionError,
    NoRuleError,
    NotAKernelError,
    ReplaceLimitError,
    UnknownFunctionError,
)
from formac.lang.parse import parse
from formac.ops import (
    ChainRules,
    coeff,
    denominator,
    deriv,
    evaluate,
    expand,
    highpow,
    lowpow,
    numerator,
    replace,
)
from formac.printing.linear import linear

__version__ = "0.1.0"

_hooks.install(linear, parse)


def __getattr__(name: str):
    """``formac.load_model``: imported on first use, with the numeric layer (numpy)."""
    if name == "load_model":
        from formac.numeric.model import load_model

        return load_model
    raise AttributeError(f"module 'formac' has no attribute {name!r}")

__all__ = [
    "ONE",
    "ZERO",
    "ChainRules",
    "FormacError",
    "FormacEvalError",
    "FormacSyntaxError",
    "FormacZeroDivisionError",
    "NoRuleError",
    "NotAKernelError",
    "ReplaceLimitError",
    "Term",
    "UnknownFunctionError",
    "add",
    "coeff",
    "denominator",
    "deriv",
    "div",
    "evaluate",
    "expand",
    "fn",
    "highpow",
    "impl",
    "linear",
    "load_model",
    "lowpow",
    "mul",
    "neg",
    "node_count",
    "num",
    "numerator",
    "parse",
    "postorder",
    "power",
    "replace",
    "sub",
    "sym",
]

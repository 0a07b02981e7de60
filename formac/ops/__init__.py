"""The FORMAC operations, each a function over canonical terms:
EXPAND, COEFF/HIGHPOW/LOWPOW, DERIV (with DIFF/CHAIN rules), REPLACE,
NUM/DEN and EVAL."""

from formac.ops.coeff import coeff, highpow, lowpow
from formac.ops.deriv import ChainRules, deriv
from formac.ops.evaluate import evaluate
from formac.ops.expand import expand
from formac.ops.numden import denominator, numerator
from formac.ops.replace import replace

__all__ = ["ChainRules", "coeff", "denominator", "deriv", "evaluate", "expand", "highpow",
           "lowpow", "numerator", "replace"]

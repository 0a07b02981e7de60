"""Names the language treats as calls rather than subscripted variables."""

from formac.core.functions import FUNCTIONS

OPERATIONS = frozenset(
    {"EXPAND", "COEFF", "COEFF_LIST", "DERIV", "REPLACE", "REPLACE_ALL", "HIGHPOW", "LOWPOW",
     "NUM", "DEN", "EVAL", "CHAIN", "DIFF"}
)
CALLABLE_NAMES = frozenset(FUNCTIONS) | OPERATIONS

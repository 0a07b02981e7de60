"""The registry of elementary functions the kernel knows.

One entry per function: its arity, its parity (so ``SIN(-X)`` becomes
``-SIN(X)``; one-argument functions only), its exact values at exact points
(``SIN(0) = 0``, ``ATAN2(0, 1) = 0``), and its floating-point implementation
(used to fold float arguments and by EVAL).  ``ATAN2(Y, X)`` is the angle of
the point ``(X, Y)``, as FORTRAN's ``ATAN2`` and C's ``atan2``.
Derivative rules live in :mod:`formac.ops.deriv`, printer names in the
printers; each is one table row keyed by the same name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from formac.errors import FormacEvalError, UnknownFunctionError


@dataclass(frozen=True)
class FunctionSpec:
    name: str
    nargs: int
    parity: str | None  # "odd", "even" or None (one-argument functions only)
    # exact argument -> exact value; the tuple of the arguments when nargs > 1
    exact: dict = field(default_factory=dict)
    fl: object = None  # float implementation, fl(*float_args)
    domain: object = None  # predicate on float args; False -> domain error


def _log(x: float) -> float:
    if x <= 0:
        raise FormacEvalError(f"LOG of a non-positive number ({x!r})")
    return math.log(x)


def _sqrt(x: float) -> float:
    if x < 0:
        raise FormacEvalError(f"SQRT of a negative number ({x!r})")
    return math.sqrt(x)


def _asin(x: float) -> float:
    if not -1.0 <= x <= 1.0:
        raise FormacEvalError(f"ASIN outside [-1, 1] ({x!r})")
    return math.asin(x)


def _acos(x: float) -> float:
    if not -1.0 <= x <= 1.0:
        raise FormacEvalError(f"ACOS outside [-1, 1] ({x!r})")
    return math.acos(x)


FUNCTIONS: dict[str, FunctionSpec] = {
    spec.name: spec
    for spec in (
        FunctionSpec("SIN", 1, "odd", {0: 0}, math.sin),
        FunctionSpec("COS", 1, "even", {0: 1}, math.cos),
        FunctionSpec("TAN", 1, "odd", {0: 0}, math.tan),
        FunctionSpec("EXP", 1, None, {0: 1}, math.exp),
        FunctionSpec("LOG", 1, None, {1: 0}, _log),
        FunctionSpec("SQRT", 1, None, {0: 0, 1: 1}, _sqrt),
        FunctionSpec("ATAN", 1, "odd", {0: 0}, math.atan),
        FunctionSpec("ASIN", 1, "odd", {0: 0}, _asin),
        FunctionSpec("ACOS", 1, None, {1: 0}, _acos),
        FunctionSpec("SINH", 1, "odd", {0: 0}, math.sinh),
        FunctionSpec("COSH", 1, "even", {0: 1}, math.cosh),
        FunctionSpec("TANH", 1, "odd", {0: 0}, math.tanh),
        FunctionSpec("ABS", 1, "even", {0: 0}, abs),
        FunctionSpec("ATAN2", 2, None, {(0, 1): 0}, math.atan2),
    )
}


def spec(name: str) -> FunctionSpec:
    """The registry entry for ``name``; :class:`UnknownFunctionError` if none."""
    try:
        return FUNCTIONS[name]
    except KeyError:
        known = ", ".join(sorted(FUNCTIONS))
        raise UnknownFunctionError(f"unknown function {name} (known: {known})") from None

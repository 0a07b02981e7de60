"""The registry of elementary functions the kernel knows.

One entry per function: its arity, its parity (so ``SIN(-X)`` becomes
``-SIN(X)``; one-argument functions only), its exact values at exact points
(``SIN(0) = 0``, ``ABS(-3) = 3``, ``ATAN2(0, 1) = 0``), and its floating-point
implementation (used to fold float arguments and by EVAL); or, for ``SQRT``,
the power of its argument it is (``SQRT(X)`` is the term ``X**(1/2)``, so it
needs no other entry).  ``ATAN2(Y, X)`` is the angle of the point ``(X, Y)``,
as FORTRAN's ``ATAN2`` and C's ``atan2``.
Derivative rules live in :mod:`formac.ops.deriv`, printer names in the
printers; each is one table row keyed by the same name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from formac.errors import FormacEvalError, UnknownFunctionError


@dataclass(frozen=True)
class FunctionSpec:
    name: str
    nargs: int
    parity: str | None  # "odd", "even" or None (one-argument functions only)
    # exact argument -> exact value, or None where it is irrational; the tuple
    # of the arguments when nargs > 1
    exact: object = None
    fl: object = None  # float implementation, fl(*float_args)
    power: Fraction | None = None  # the function is its argument to this power

    def at_floats(self, values) -> float:
        """The float value at ``values`` (numbers); a float overflow or a
        point outside the domain is a :class:`FormacEvalError`, named with the
        function and the point unless the implementation names the domain
        itself (``LOG of a non-positive number``)."""
        try:
            return float(self.fl(*map(float, values)))
        except FormacEvalError:
            raise
        except (OverflowError, ValueError) as e:
            raise FormacEvalError(f"{self.call_text(values)}: {e}") from None

    def call_text(self, values) -> str:
        """``NAME(v1, v2)``: the function at the numbers ``values``."""
        return f"{self.name}({', '.join(map(repr, values))})"


def _at(values: dict):
    """The exact values of a function known at a few exact points."""
    return values.get


def _log(x: float) -> float:
    if x <= 0:
        raise FormacEvalError(f"LOG of a non-positive number ({x!r})")
    return math.log(x)


def _asin(x: float) -> float:
    if not -1.0 <= x <= 1.0:
        raise FormacEvalError(f"ASIN outside [-1, 1] ({x!r})")
    return math.asin(x)


def _acos(x: float) -> float:
    if not -1.0 <= x <= 1.0:
        raise FormacEvalError(f"ACOS outside [-1, 1] ({x!r})")
    return math.acos(x)


def _atan2_exact(yx: tuple):
    """ATAN2(0, X) is 0 for X > 0 (a point on the positive axis)."""
    y, x = yx
    return 0 if y == 0 and x > 0 else None


# The exact values are all there are at exact (rational) points: SIN, COS, TAN,
# EXP, ATAN, ASIN and their hyperbolic kin are transcendental at every nonzero
# rational (Lindemann-Weierstrass), LOG at every rational but 1, ACOS but at 1,
# ATAN2 but on the positive axis.
FUNCTIONS: dict[str, FunctionSpec] = {
    spec.name: spec
    for spec in (
        FunctionSpec("SIN", 1, "odd", _at({0: 0}), math.sin),
        FunctionSpec("COS", 1, "even", _at({0: 1}), math.cos),
        FunctionSpec("TAN", 1, "odd", _at({0: 0}), math.tan),
        FunctionSpec("EXP", 1, None, _at({0: 1}), math.exp),
        FunctionSpec("LOG", 1, None, _at({1: 0}), _log),
        FunctionSpec("SQRT", 1, None, power=Fraction(1, 2)),  # X**(1/2): never a function
        FunctionSpec("ATAN", 1, "odd", _at({0: 0}), math.atan),
        FunctionSpec("ASIN", 1, "odd", _at({0: 0}), _asin),
        FunctionSpec("ACOS", 1, None, _at({1: 0}), _acos),
        FunctionSpec("SINH", 1, "odd", _at({0: 0}), math.sinh),
        FunctionSpec("COSH", 1, "even", _at({0: 1}), math.cosh),
        FunctionSpec("TANH", 1, "odd", _at({0: 0}), math.tanh),
        FunctionSpec("ABS", 1, "even", abs, abs),
        FunctionSpec("ATAN2", 2, None, _atan2_exact, math.atan2),
    )
}


def spec(name: str) -> FunctionSpec:
    """The registry entry for ``name``; :class:`UnknownFunctionError` if none."""
    try:
        return FUNCTIONS[name]
    except KeyError:
        known = ", ".join(sorted(FUNCTIONS))
        raise UnknownFunctionError(f"unknown function {name} (known: {known})") from None

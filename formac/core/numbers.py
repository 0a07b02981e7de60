"""Exact numbers: Python ``int`` and ``fractions.Fraction``, and ``float`` only
when the input had one."""

from __future__ import annotations

from fractions import Fraction
from numbers import Rational

from formac.errors import FormacEvalError, FormacZeroDivisionError

#: Exact results larger than this many bits are refused (``9**9**9`` would
#: otherwise run for hours): a script error, not a hang.
MAX_BITS = 1 << 22


def _check_size(base, exp: int) -> None:
    if exp > 1:
        b = abs(base)
        bits = max(b.numerator.bit_length(), b.denominator.bit_length()) if type(b) is Fraction \
            else b.bit_length()
        if bits > 1 and (bits - 1) * exp > MAX_BITS:
            raise FormacEvalError(f"the exact value of {base}**{exp} has more than "
                                  f"{MAX_BITS} bits")

Number = int | Fraction | float


def normalize(v) -> Number:
    """Canonical Python number: a Fraction with denominator 1 becomes an int,
    bools become ints, integral float exponents are not touched here."""
    t = type(v)
    if t is int or t is float:
        return v
    if t is Fraction:
        return v.numerator if v.denominator == 1 else v
    if t is bool:
        return int(v)
    if isinstance(v, Rational):
        return normalize(Fraction(v.numerator, v.denominator))
    if isinstance(v, float):
        return float(v)
    if isinstance(v, int):
        return int(v)
    raise TypeError(f"not a number: {v!r}")


def is_integer(v) -> bool:
    return type(v) is int


def div(a: Number, b: Number) -> Number:
    """Exact quotient; raises :class:`FormacZeroDivisionError` on an exact 0."""
    if b == 0:
        if type(b) is float and type(a) is float:
            raise FormacZeroDivisionError("division by zero (float)")
        raise FormacZeroDivisionError("division by zero")
    if type(a) is float or type(b) is float:
        return a / b
    return normalize(Fraction(a, b))


def int_root(n: int, k: int) -> int | None:
    """The exact integer k-th root of n >= 0, or None."""
    if n < 0:
        return None
    if n < 2:
        return n
    r = round(n ** (1.0 / k))
    for c in (r - 1, r, r + 1):
        if c >= 0 and c**k == n:
            return c
    # float estimate may be off for huge n: Newton on integers
    x = 1 << ((n.bit_length() + k - 1) // k)
    while True:
        y = ((k - 1) * x + n // x ** (k - 1)) // k
        if y >= x:
            break
        x = y
    return x if x**k == n else None


def power(base: Number, exp: Number) -> Number | None:
    """base**exp when the result is exact (or float input); None when it would be
    irrational (left symbolic by the caller)."""
    if type(base) is float or type(exp) is float:
        if base == 0 and exp < 0:
            raise FormacZeroDivisionError("0 raised to a negative power")
        if base < 0 and type(exp) is float and not float(exp).is_integer():
            return None
        try:
            return float(base) ** exp
        except OverflowError:
            raise FormacEvalError(f"{base}**{exp} overflows a float") from None
    if type(exp) is int:
        if base == 0 and exp < 0:
            raise FormacZeroDivisionError("0 raised to a negative power")
        _check_size(base, abs(exp))
        if exp >= 0:
            return normalize(Fraction(base) ** exp) if type(base) is Fraction else base**exp
        return normalize(Fraction(1) / Fraction(base) ** (-exp))
    # rational exponent p/q
    p, q = exp.numerator, exp.denominator
    fb = Fraction(base)
    if fb < 0:
        return None
    num = int_root(fb.numerator, q)
    den = int_root(fb.denominator, q)
    if num is None or den is None:
        return None
    root = Fraction(num, den)
    if root == 0 and p < 0:
        raise FormacZeroDivisionError("0 raised to a negative power")
    return normalize(root**p)

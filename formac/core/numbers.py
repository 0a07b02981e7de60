"""Exact numbers: Python ``int`` and ``fractions.Fraction``, and ``float`` only
when the input had one."""

from __future__ import annotations

from fractions import Fraction
from math import gcd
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
    if n.bit_length() < 1000:  # a float holds n: its root is a close first guess
        r = round(n ** (1.0 / k))
        for c in (r - 1, r, r + 1):
            if c >= 0 and c**k == n:
                return c
        if n.bit_length() < 50:  # the guess is exact to the unit there
            return None
    # Newton on integers (the float estimate may be off, or overflow, for huge n)
    x = 1 << ((n.bit_length() + k - 1) // k)
    while True:
        y = ((k - 1) * x + n // x ** (k - 1)) // k
        if y >= x:
            break
        x = y
    return x if x**k == n else None


def power(base: Number, exp: Number) -> Number | None:
    """base**exp when the result is exact (or float input); None when it would be
    irrational or not real (left symbolic by the caller)."""
    if type(base) is float or type(exp) is float:
        if base == 0 and exp < 0:
            raise FormacZeroDivisionError("0 raised to a negative power")
        if base < 0 and not float(exp).is_integer():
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


# ---- radicals: an exact number under a rational exponent ---------------------------------

_SMALL_PRIMES = [p for p in range(2, 1000) if all(p % q for q in range(2, int(p**0.5) + 1))]
# Miller-Rabin with these bases is exact below 3.3 * 10**24 (and a strong
# probable-prime test above that)
_MR_BASES = _SMALL_PRIMES[:13]
#: Pollard's rho gives up on a composite cofactor after this many steps (about
#: 0.1 s): a composite without a prime factor below about 10**8 may be kept whole.
RHO_STEPS = 1 << 14
#: ... and is not tried on a cofactor of more bits than this (its steps would be slow).
RHO_BITS = 256


def _is_prime(n: int) -> bool:
    if n < 2:
        return False
    for p in _MR_BASES:
        if n % p == 0:
            return n == p
    d, s = n - 1, 0
    while d % 2 == 0:
        d //= 2
        s += 1
    for a in _MR_BASES:
        x = pow(a, d, n)
        if x == 1 or x == n - 1:
            continue
        for _ in range(s - 1):
            x = x * x % n
            if x == n - 1:
                break
        else:
            return False
    return True


def _rho(n: int) -> int | None:
    """A nontrivial factor of the odd composite ``n`` (Pollard-Brent, fixed
    seeds: the same answer every run), or None after :data:`RHO_STEPS` steps."""
    for c in (1, 3):
        y, r, q, g, steps = 2, 1, 1, 1, 0
        x = ys = y
        while g == 1 and steps < RHO_STEPS:
            x = y
            for _ in range(r):
                y = (y * y + c) % n
            k = 0
            while k < r and g == 1:
                ys = y
                for _ in range(min(128, r - k)):
                    y = (y * y + c) % n
                    q = q * abs(x - y) % n
                g = gcd(q, n)
                k += 128
            r *= 2
            steps += r
        if g == n:  # the batch overshot: step back one at a time
            g = 1
            while g == 1:
                ys = (ys * ys + c) % n
                g = gcd(abs(x - ys), n)
        if 1 < g < n:
            return g
    return None


def _prime_root(n: int, limit: int) -> tuple[int, int] | None:
    """``(b, p)`` with ``n == b**p`` for the smallest prime ``p <= limit``, or None."""
    for p in _SMALL_PRIMES:
        if p > limit:
            return None
        b = int_root(n, p)
        if b is not None:
            return b, p
    return None  # pragma: no cover - limit is below 1000 for any n that fits in memory


def _factor_into(n: int, out: dict, mult: int) -> None:
    """Add the factorisation of ``n >= 2`` (times ``mult``) to ``out``: primes,
    and a composite that Pollard's rho could not split kept whole (after its
    perfect powers are taken out)."""
    for p in _SMALL_PRIMES:
        if p * p > n:
            break
        if n % p == 0:
            k = 0
            while n % p == 0:
                n //= p
                k += 1
            out[p] = out.get(p, 0) + k * mult
    if n == 1:
        return
    if n < 1_000_000:  # no prime factor below 1000 and below 1000**2: a prime
        out[n] = out.get(n, 0) + mult
        return
    stack = [(n, mult)]
    while stack:
        m, k = stack.pop()
        if _is_prime(m):
            out[m] = out.get(m, 0) + k
            continue
        # no prime below 1000 divides m: a perfect power b**p of it has b > 1000
        root = _prime_root(m, m.bit_length() // 9)
        if root is not None:
            stack.append((root[0], k * root[1]))
            continue
        f = _rho(m) if m.bit_length() <= RHO_BITS else None
        if f is None:
            out[m] = out.get(m, 0) + k
        else:
            stack += [(f, k), (m // f, k)]


_factorisations: dict[int, tuple] = {}


def factorise(n: int) -> tuple:
    """``((p1, k1), (p2, k2), ...)`` with ``n == p1**k1 * p2**k2 * ...`` for an
    int ``n >= 2``, sorted: the primes of ``n``, except that a composite factor
    Pollard's rho cannot split within :data:`RHO_STEPS` steps stays whole."""
    f = _factorisations.get(n)
    if f is None:
        out: dict = {}
        _factor_into(n, out, 1)
        f = tuple(sorted(out.items()))
        if len(_factorisations) < 10_000:
            _factorisations[n] = f
    return f


def radical(base, exp: Fraction) -> tuple:
    """The canonical form of ``base**exp`` for an exact ``base`` (int or
    Fraction) and a non-integer Fraction ``exp``: ``(c, ((b1, f1), ...))``
    with ``base**exp == c * b1**f1 * ...`` where c is an exact number, the
    ``bi`` are -1 and primes (see :func:`factorise`) in increasing order, and
    every ``fi`` is a Fraction strictly between 0 and 1.  ``8**(1/2)`` is
    ``(2, ((2, 1/2),))``, ``12**(-1/2)`` is ``(1/6, ((3, 1/2),))``,
    ``(-4)**(1/2)`` is ``(2, ((-1, 1/2),))``: powers of negative numbers are
    principal values, ``(-n)**e = (-1)**e * n**e``, with ``(-1)**e`` for e in
    (0, 1) the point ``exp(i*pi*e)`` of the unit circle."""
    fb = Fraction(base)
    if fb == 0:
        if exp < 0:
            raise FormacZeroDivisionError("0 raised to a negative power")
        return 0, ()
    coeff = 1
    parts = []
    if fb < 0:
        parts.append((-1, 1))
        fb = -fb
    for n, sign in ((fb.numerator, 1), (fb.denominator, -1)):
        if n > 1:
            parts += [(p, sign * k) for p, k in factorise(n)]
    pairs = []
    for p, k in sorted(parts):
        e = exp * k
        whole = e.numerator // e.denominator
        frac = e - whole
        if whole:
            coeff = coeff * power(p, whole)
        if frac:
            pairs.append((p, frac))
    return normalize(coeff), tuple(pairs)

"""The one validation pass over arguments: a ValueError naming the argument.

Every public entry point of the numeric layer checks all its arguments
before the first right-hand side is evaluated, with the functions here, and
every message names the argument in backticks, as SciPy's do:
``"`rtol` must be a positive finite number, got 0.0"``.
"""

from __future__ import annotations

import math
from fractions import Fraction
from numbers import Integral, Real

import numpy as np

__all__ = ["atol_value", "callable_or_none", "choice", "exact_times", "integer", "number",
           "numbers", "output_times", "sample_times", "shown", "switches"]


def shown(v) -> str:
    """``v`` as a message shows it: numpy numbers and arrays as plain Python
    numbers and lists (``2.0``, not ``np.float64(2.0)``)."""
    if isinstance(v, np.generic):
        v = v.item()
    elif isinstance(v, np.ndarray):
        v = v.tolist()
    elif isinstance(v, list | tuple):
        v = type(v)(x.item() if isinstance(x, np.generic) else x for x in v)
    return repr(v)


def _is_number(v) -> bool:
    return isinstance(v, Real) and not isinstance(v, bool)


def number(name: str, v, *, positive: bool = False, minimum: float | None = None) -> float:
    """``v`` as a finite float; ``positive`` (> 0) or ``minimum`` (>= it) when asked."""
    if not _is_number(v) or not math.isfinite(v):
        what = "a positive finite number" if positive else "a finite number"
        raise ValueError(f"`{name}` must be {what}, got {shown(v)}")
    v = float(v)
    if positive and not v > 0:
        raise ValueError(f"`{name}` must be a positive finite number, got {shown(v)}")
    if minimum is not None and v < minimum:
        raise ValueError(f"`{name}` must be at least {minimum:g}, got {shown(v)}")
    return v


def integer(name: str, v, *, minimum: int | None = None) -> int:
    """``v`` as an int (not a bool, not a float), at least ``minimum``."""
    if isinstance(v, bool) or not isinstance(v, Integral):
        raise ValueError(f"`{name}` must be an integer, got {shown(v)}")
    if minimum is not None and v < minimum:
        raise ValueError(f"`{name}` must be an integer >= {minimum}, got {shown(v)}")
    return int(v)


def numbers(name: str, v, size: int | None = None) -> np.ndarray:
    """``v`` as a 1-D array of finite floats (of ``size`` entries when given)."""
    if _is_number(v):
        v = [v]
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`{name}` must be numbers, got {shown(v)}") from None
    floats = isinstance(v, np.ndarray) and v.dtype.kind == "f"  # (no bools in them)
    if a.ndim != 1 or (not floats and any(isinstance(x, bool)
                                          for x in np.ravel(np.array(v, dtype=object)))):
        raise ValueError(f"`{name}` must be a sequence of numbers, got {shown(v)}")
    if size is not None and a.size != size:
        raise ValueError(f"`{name}` must have {size} numbers, got {a.size}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"`{name}` must be finite, got {shown(v)}")
    return a


def choice(name: str, v, allowed) -> str:
    """``v``, one of ``allowed`` (strings)."""
    if not isinstance(v, str) or v not in allowed:
        raise ValueError(f"`{name}` must be one of {', '.join(allowed)}; got {shown(v)}")
    return v


def callable_or_none(name: str, v):
    if v is not None and not callable(v):
        raise ValueError(f"`{name}` must be callable or None, got {shown(v)}")
    return v


def span(t_span) -> tuple[float, float]:
    """``(t0, t1)`` of ``t_span``: two finite numbers, ``t0 < t1``."""
    try:
        t0, t1 = (float(t) for t in t_span)
    except (TypeError, ValueError):
        raise ValueError("`t_span` must be a pair of numbers (t0, t1)") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
        raise ValueError(f"`t_span` must be finite with t_span[0] < t_span[1], got {shown(t_span)}")
    return t0, t1


def atol_value(v, n: int):
    """``atol``: a non-negative finite scalar, or one per state."""
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`atol` must be a non-negative number or {n} of them, got {shown(v)}") \
            from None
    if isinstance(v, bool) or a.shape not in ((), (n,)) or not np.all(np.isfinite(a)) \
            or np.any(a < 0):
        raise ValueError(f"`atol` must be non-negative and finite, a scalar or of shape ({n},); "
                         f"got {shown(v)}")
    return float(a) if a.ndim == 0 else a


def sample_times(name: str, v, t0: float, t1: float) -> np.ndarray:
    """Strictly increasing finite times within ``[t0, t1]`` (``t_eval``)."""
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`{name}` must be a 1-D array of times, got {shown(v)}") from None
    if a.ndim != 1 or not np.all(np.isfinite(a)):
        raise ValueError(f"`{name}` must be a 1-D array of finite times")
    if np.any(np.diff(a) <= 0):
        raise ValueError(f"`{name}` must be strictly increasing")
    if a.size and (a[0] < t0 or a[-1] > t1):
        raise ValueError(f"`{name}` must lie within [{t0:g}, {t1:g}] (the integration "
                         f"interval), got {a[0]:g} .. {a[-1]:g}")
    return a


def exact_times(step, t_end: float, t0: float = 0.0) -> np.ndarray:
    """``t0 + k * step`` for ``k = 0, 1, ...`` up to ``t_end``, and ``t_end``.

    Each time is ``float(k * Fraction(str(step)))`` (plus ``t0``): exact
    decimal multiples, never an accumulated sum (``0.1 * 3`` is not 0.3, this
    gives 0.3)."""
    frac = Fraction(str(step))
    span = Fraction(str(t_end)) - Fraction(str(t0))
    n = math.floor(span / frac)
    times = [float(Fraction(str(t0)) + k * frac) for k in range(n + 1)]
    if times[-1] != t_end:
        times.append(float(t_end))
    return np.array(times)


def output_times(t_end: float, output_step, t_eval):
    """The output times of a run from 0 to ``t_end``: ``t_eval`` as given, or
    :func:`exact_times` of ``output_step`` (default 1 s)."""
    if t_eval is not None and output_step is not None:
        raise ValueError("give `t_eval` or `output_step`, not both")
    if t_eval is not None:
        return sample_times("t_eval", t_eval, 0.0, t_end)
    step = 1.0 if output_step is None else number("output_step", output_step, positive=True)
    return exact_times(step, t_end)


def switches(v, t_end: float) -> list:
    """``[(t, {name: value}), ...]`` with increasing times inside ``(0, t_end)``."""
    out = []
    t_prev = 0.0
    try:
        items = list(v)
    except TypeError:
        raise ValueError("`switches` must be a sequence of (time, {name: value}) pairs") \
            from None
    for item in items:
        try:
            t, changes = item
        except (TypeError, ValueError):
            raise ValueError("`switches` must be a sequence of (time, {name: value}) pairs") \
                from None
        t = number("switches", t, positive=True)
        if not t_prev < t < t_end:
            raise ValueError(f"`switches`: the times must increase within (0, t_end = "
                             f"{t_end:g}), got {t:g}")
        if not isinstance(changes, dict):
            raise ValueError(f"`switches`: the changes at t = {t:g} must be a dict "
                             "{name: value}")
        out.append((t, changes))
        t_prev = t
    return out

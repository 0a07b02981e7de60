"""Parameters in time: a constant or a table, switched on in windows.

A :class:`Schedule` gives a parameter (or a whole family, one value per
member) a value that depends on time.  Its value or its slope may jump at
known times (:meth:`Schedule.breakpoints`): a simulation integrates from one
to the next, and on each such segment the value is an affine function of
time, ``a + b t`` (:meth:`Schedule.affine`), so the right-hand side is smooth
inside every integration.  Outside its windows (``on``) a schedule is 0.
"""

from __future__ import annotations

import numpy as np

from formac.numeric import validate

__all__ = ["Schedule"]


class Schedule:
    """A value in time: a constant, or a table, acting in given windows.

    Parameters
    ----------
    value : float or sequence of float, optional
        A constant value (mutually exclusive with ``times``/``values``).
    times, values : sequences, optional
        A table: strictly increasing times and the value at each (a number,
        or one number per family member).  Before the first time the first
        value holds, after the last the last one.
    interpolation : {"linear", "step"}
        Between table times: linear, or the value of the previous time held.
    on : sequence of (start, end), optional
        The value acts only for ``start <= t < end`` (windows in increasing
        order, not overlapping) and is 0 outside them; without ``on`` it acts
        all the time.
    """

    def __init__(self, value=None, times=None, values=None, interpolation="linear",
                 on=None) -> None:
        if (value is None) == (times is None) or (times is None) != (values is None):
            raise ValueError("a schedule has either a `value` or `times` and `values`")
        if value is not None:
            v = np.asarray(validate.numbers("value", value), dtype=float)
            self.times = np.zeros(1)
            self.values = (v[0:1] if np.ndim(value) == 0 else v[None, :])
        else:
            self.times = validate.numbers("times", times)
            if self.times.size == 0 or np.any(np.diff(self.times) <= 0):
                raise ValueError("`times` must be non-empty and strictly increasing")
            try:
                vals = np.array(values, dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f"`values` must be numbers, got {validate.shown(values)}") \
                    from None
            if vals.ndim not in (1, 2) or vals.shape[0] != self.times.size:
                raise ValueError(f"`values` must have one entry per time ({self.times.size}), "
                                 f"got shape {vals.shape}")
            if not np.all(np.isfinite(vals)):
                raise ValueError("`values` must be finite")
            self.values = vals
        self.interpolation = validate.choice("interpolation", interpolation, ("linear", "step"))
        self.on = _windows(on)

    @property
    def size(self) -> int | None:
        """Numbers per value: None for a scalar schedule, else the family's size."""
        return None if self.values.ndim == 1 else self.values.shape[1]

    @property
    def table(self) -> bool:
        return self.times.size > 1

    def breakpoints(self) -> list[float]:
        """Times where the value or its slope may jump."""
        out = [t for w in self.on for t in w]
        if self.table:
            out += self.times.tolist()
        return sorted(set(out))

    def active(self, t: float) -> bool:
        return not self.on or any(a <= t < b for a, b in self.on)

    def affine(self, ta: float, tb: float):
        """``(a, b)`` with value ``a + b t`` on the open interval ``(ta, tb)``,
        which must contain no breakpoint; arrays of the value's shape."""
        mid = 0.5 * (ta + tb)
        zero = np.zeros_like(self.values[0])
        if not self.active(mid):
            return zero, zero
        i = int(np.searchsorted(self.times, mid, side="right")) - 1
        if i < 0:
            return self.values[0], zero
        if i >= self.times.size - 1 or self.interpolation == "step":
            return self.values[i], zero
        t0, t1 = self.times[i], self.times[i + 1]
        slope = (self.values[i + 1] - self.values[i]) / (t1 - t0)
        return self.values[i] - slope * t0, slope

    def __call__(self, t: float):
        """The value at ``t`` (right-continuous at breakpoints)."""
        t = float(t)
        a, b = self.affine(t, t + 1e-12 * max(1.0, abs(t)))
        return a + b * t

    def __repr__(self) -> str:
        kind = "table" if self.table else "constant"
        return f"Schedule({kind}, {self.interpolation}, on={self.on})"


def _windows(on) -> tuple:
    out: list = []
    for i, w in enumerate(on or ()):
        a, b = validate.numbers(f"on[{i}]", w, size=2).tolist()
        if b <= a:
            raise ValueError(f"`on`: a window must end after it starts, got [{a:g}, {b:g}]")
        if out and a < out[-1][1]:
            raise ValueError("`on`: the windows must be in increasing order and not overlap")
        out.append((a, b))
    return tuple(out)

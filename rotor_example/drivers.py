"""Run-time values of the effects' atoms: loads in time, the motor law, the orbit.

The derivation (:mod:`rotor_example.effects`) leaves atoms in X and Y: ``F(K)``,
``T(K)``, ``TM``, ``CH``, ``KS``, ``Q0``, ``N2``, ``O(K)`` (``QA``, the hinge
angle, comes from the state).  A :class:`Drivers` gives each of them a value:
fixed for the run (coefficients), or a function of ``(t, y)`` evaluated at
every right-hand side.

Loads that switch or follow a table are discontinuous (in value, or in slope)
at known times.  :meth:`Drivers.breakpoints` lists those times; the simulation
integrates from one to the next, and :meth:`Drivers.segment` gives the leaves
for one such segment, on which every load is an affine function of t
(``a + b t``), so the right-hand side is smooth inside each integration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["PD", "Drivers", "Orbit", "Schedule"]


class Schedule:
    """A load in time: a constant, or a table, switched on in given windows.

    Parameters
    ----------
    value : float or sequence of float, optional
        The constant value (mutually exclusive with ``times``/``values``).
    times, values : sequences, optional
        A table: strictly increasing times and the value at each.  Before
        the first time the first value holds, after the last the last one.
    interpolation : {"linear", "step"}
        Between table times: linear, or the value of the previous time held.
    on : sequence of (start, end), optional
        The load acts only for ``start <= t < end`` (windows in increasing
        order, not overlapping); without ``on`` it acts all the time.
    """

    def __init__(self, value=None, times=None, values=None, interpolation="linear",
                 on=None) -> None:
        if (value is None) == (times is None):
            raise ValueError("a schedule has either a `value` or `times` and `values`")
        if value is not None:
            self.times = np.zeros(1)
            self.values = np.asarray(value, dtype=float)[None, ...]
        else:
            self.times = np.asarray(times, dtype=float)
            self.values = np.asarray(values, dtype=float)
            if self.values.shape[:1] != self.times.shape or np.any(np.diff(self.times) <= 0):
                raise ValueError("`times` must increase strictly and match `values`")
        if interpolation not in ("linear", "step"):
            raise ValueError("`interpolation` must be 'linear' or 'step'")
        self.interpolation = interpolation
        self.on = [tuple(map(float, w)) for w in (on or ())]

    @property
    def table(self) -> bool:
        return len(self.times) > 1

    def breakpoints(self) -> list[float]:
        """Times where the value or its slope may jump."""
        out = [t for w in self.on for t in w]
        if self.table:
            out += self.times.tolist()
        return out

    def active(self, t: float) -> bool:
        return not self.on or any(a <= t < b for a, b in self.on)

    def affine(self, ta: float, tb: float):
        """``(a, b)`` with value ``a + b t`` on the open interval ``(ta, tb)``,
        which must contain no breakpoint."""
        mid = 0.5 * (ta + tb)
        zero = np.zeros_like(self.values[0])
        if not self.active(mid):
            return zero, zero
        i = int(np.searchsorted(self.times, mid, side="right")) - 1
        if i < 0:
            return self.values[0], zero
        if i >= len(self.times) - 1 or self.interpolation == "step":
            return self.values[i], zero
        t0, t1 = self.times[i], self.times[i + 1]
        slope = (self.values[i + 1] - self.values[i]) / (t1 - t0)
        return self.values[i] - slope * t0, slope

    def __call__(self, t: float):
        """The value at ``t`` (right-continuous at breakpoints)."""
        a, b = self.affine(t, t + 1e-12 * max(1.0, abs(t)))
        return a + b * t


@dataclass(frozen=True)
class PD:
    """Hinge-motor law holding the rotor rate ``rate``:
    ``TM = kd (rate - u4) + kp (q_ref(t) - q)``, ``q_ref = angle0 + rate t``:
    proportional on the angle that turns at ``rate``, derivative on the rate
    error (so the rate is held without a steady-state angle lag).
    """

    rate: float
    kp: float
    kd: float
    angle0: float = 0.0

    def __call__(self, t: float, y) -> float:
        return self.kd * (self.rate - y[4]) + self.kp * (self.angle0 + self.rate * t - y[0])


@dataclass(frozen=True)
class Orbit:
    """A circular orbit: the radial unit vector ``o`` turns in N at the mean
    motion ``n = sqrt(mu / radius**3)`` about the orbit normal.

    ``o_N(t) = cos(n t) radial + sin(n t) (normal x radial)``; its b-frame
    components are ``C^T o_N`` with ``C`` the direction cosines of the Euler
    parameters (normalized, so a rounding drift of their norm does not scale
    ``o``).
    """

    mu: float
    radius: float
    normal: tuple
    radial: tuple

    @property
    def n(self) -> float:
        return math.sqrt(self.mu / self.radius ** 3)

    @property
    def n2(self) -> float:
        return self.mu / self.radius ** 3

    def radial_n(self, t: float) -> np.ndarray:
        """``o`` in N at time ``t``."""
        r = np.asarray(self.radial, dtype=float)
        s = np.cross(np.asarray(self.normal, dtype=float), r)
        return math.cos(self.n * t) * r + math.sin(self.n * t) * s

    def function(self):
        """``O(t, y)``: the b-frame components of ``o`` for the state ``y``."""
        n = self.n
        r1, r2, r3 = map(float, self.radial)
        s1, s2, s3 = map(float, np.cross(self.normal, self.radial))
        cos, sin = math.cos, math.sin

        def o_b(t, y):
            c, s = cos(n * t), sin(n * t)
            o1, o2, o3 = c * r1 + s * s1, c * r2 + s * s2, c * r3 + s * s3
            e1, e2, e3, e4 = y[8], y[9], y[10], y[11]
            k = 2.0 / (e1 * e1 + e2 * e2 + e3 * e3 + e4 * e4)
            c11 = 1 - k * (e2 * e2 + e3 * e3)
            c12 = k * (e1 * e2 - e3 * e4)
            c13 = k * (e3 * e1 + e2 * e4)
            c21 = k * (e1 * e2 + e3 * e4)
            c22 = 1 - k * (e3 * e3 + e1 * e1)
            c23 = k * (e2 * e3 - e1 * e4)
            c31 = k * (e3 * e1 - e2 * e4)
            c32 = k * (e2 * e3 + e1 * e4)
            c33 = 1 - k * (e1 * e1 + e2 * e2)
            return [c11 * o1 + c21 * o2 + c31 * o3, c12 * o1 + c22 * o2 + c32 * o3,
                    c13 * o1 + c23 * o2 + c33 * o3]

        return o_b


@dataclass
class Drivers:
    """The values of a scene's effect atoms.

    Attributes
    ----------
    fixed : dict
        Leaf name -> value for the whole run (``"CH": 0.2``).
    schedules : dict
        Leaf name -> :class:`Schedule` (``"F"``, ``"T"``, ``"TM"``).
    laws : dict
        Leaf name -> ``f(t, y)`` (the PD motor law ``"TM"``).
    orbit : Orbit or None
        The gravity-gradient orbit (leaves ``N2`` and ``O``).
    """

    fixed: dict = field(default_factory=dict)
    schedules: dict = field(default_factory=dict)
    laws: dict = field(default_factory=dict)
    orbit: Orbit | None = None

    def leaves(self) -> set:
        out = set(self.fixed) | set(self.schedules) | set(self.laws)
        return out | ({"N2", "O"} if self.orbit is not None else set())

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Sorted times strictly inside ``(t0, t1)`` where a load jumps."""
        ts = {t for s in self.schedules.values() for t in s.breakpoints()}
        return sorted(t for t in ts if t0 < t < t1)

    def segment(self, ta: float, tb: float):
        """Leaves for ``(ta, tb)``: ``(fixed, dynamic)``, ``fixed`` a dict of
        values and ``dynamic`` a list of ``(name, f(t, y))``."""
        fixed = dict(self.fixed)
        dynamic = list(self.laws.items())
        for name, sched in self.schedules.items():
            a, b = sched.affine(ta, tb)
            if np.any(b != 0):
                dynamic.append((name, _affine(a, b)))
            else:
                fixed[name] = a.tolist() if np.ndim(a) else float(a)
        if self.orbit is not None:
            fixed["N2"] = self.orbit.n2
            dynamic.append(("O", self.orbit.function()))
        return fixed, dynamic

    def whole(self):
        """Leaves for the whole run, ``(fixed, dynamic)`` as :meth:`segment`, with
        switching loads evaluated at each t (not smooth across a switch)."""
        fixed = dict(self.fixed)
        dynamic = list(self.laws.items())
        for name, sched in self.schedules.items():
            if sched.table or sched.on:
                dynamic.append((name, _at_time(sched)))
            else:
                a = sched.values[0]
                fixed[name] = a.tolist() if np.ndim(a) else float(a)
        if self.orbit is not None:
            fixed["N2"] = self.orbit.n2
            dynamic.append(("O", self.orbit.function()))
        return fixed, dynamic

    def value(self, name: str, t: float, y):
        """One leaf's value at ``(t, y)`` (for checks and reports)."""
        if name in self.fixed:
            return self.fixed[name]
        if name in self.schedules:
            return self.schedules[name](t)
        if name in self.laws:
            return self.laws[name](t, y)
        if self.orbit is not None and name == "N2":
            return self.orbit.n2
        if self.orbit is not None and name == "O":
            return self.orbit.function()(t, y)
        raise KeyError(name)


def _affine(a, b):
    if np.ndim(a):
        a, b = a.tolist(), b.tolist()
        return lambda t, y: [ai + bi * t for ai, bi in zip(a, b, strict=True)]
    a, b = float(a), float(b)
    return lambda t, y: a + b * t


def _at_time(sched: Schedule):
    def f(t, y):
        v = sched(t)
        return v.tolist() if np.ndim(v) else float(v)

    return f

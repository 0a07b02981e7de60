"""Where a fixed-step method becomes unstable, and the guards that stop it.

The fixed-step methods ``RK4`` and ``LieRK4`` share the stability polynomial
of the classical Runge-Kutta method, ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``.
Two guards keep a run from returning garbage:

* :func:`stability_limit`: the eigenvalues of a central-difference Jacobian
  (``2 n`` right-hand sides) give the largest step for which no mode is
  amplified more than by the exact flow; the simulation checks it at the
  start of every segment and every ``stability_every`` steps;
* :func:`beyond_boundary`: in between, every step estimates ``h rho`` from
  its own two stages at ``t + h/2`` (the stiffness detection of Hairer &
  Wanner, *Solving ODEs II*, IV.2: ``h rho ~ 2 |k3 - k2| / |k2 - k1|``) and
  stops before a step beyond RK4's boundary on the imaginary axis,
  ``2 sqrt(2)``.  ``|J v| / |v|`` can exceed the spectral radius of a
  non-normal Jacobian, so this check is conservative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["RK4_BOUNDARY", "Stability", "beyond_boundary", "jacobian", "rk4_growth",
           "stability_limit", "unstable_message"]

#: RK4's stability boundary on the imaginary axis, 2 sqrt(2): |R(i y)| > 1 beyond it.
RK4_BOUNDARY = 2.0 * 2.0**0.5
_TOL = 1e-6  # amplification allowed beyond the exact flow's


def rk4_growth(z) -> np.ndarray:
    """``|R(z)|`` of the classical RK4 (and of ``LieRK4``)."""
    z = np.asarray(z, dtype=complex)
    return np.abs(1 + z * (1 + z / 2 * (1 + z / 3 * (1 + z / 4))))


def jacobian(fun, t, y, rel_step: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian ``df/dy`` at ``(t, y)``, shape (n, n); ``2 n`` calls."""
    y = np.asarray(y, dtype=float)
    J = np.empty((y.size, y.size))
    for j in range(y.size):
        d = rel_step * max(1.0, abs(y[j]))
        yp, ym = y.copy(), y.copy()
        yp[j] += d
        ym[j] -= d
        J[:, j] = (np.asarray(fun(t, yp)) - np.asarray(fun(t, ym))) / (2 * d)
    return J


@dataclass
class Stability:
    """Outcome of :func:`stability_limit`.

    Attributes
    ----------
    limit : float
        Largest step for which no eigenvalue's mode is amplified by the
        method more than by the exact flow (inf if none limits it).
    growth : float
        ``max |R(h lam)| / max(1, |exp(h lam)|)`` at the given step.
    eigenvalues : ndarray
        Eigenvalues of the Jacobian.
    nfev : int
        Right-hand sides spent.
    t : float
        Where it was computed.
    """

    limit: float
    growth: float
    eigenvalues: np.ndarray
    nfev: int
    t: float = 0.0

    def stable(self, step: float) -> bool:
        return step <= self.limit

    def message(self, step: float, method: str) -> str:
        return (f"step {step:.3g} exceeds the stability limit {self.limit:.3g} of {method} at "
                f"t = {self.t:.6g} (largest |eigenvalue| {np.abs(self.eigenvalues).max():.3g}, "
                f"growth {self.growth:.3g} per step)")


def _excess(z) -> np.ndarray:
    z = np.asarray(z, dtype=complex)
    exact = np.exp(np.minimum(z.real, 700.0))
    return rk4_growth(z) / np.maximum(1.0, exact)


def stability_limit(fun, t, y, step: float | None = None) -> Stability:
    """The RK4 stability limit of the linearization of ``fun`` at ``(t, y)``.

    For each eigenvalue ``lam`` of the Jacobian the step is increased along
    the ray ``h lam`` until ``|R(h lam)|`` first exceeds ``max(1, |exp(h
    lam)|)`` (by more than 1e-6).  On the imaginary axis the limit is
    ``2 sqrt(2) / |lam|``; a growing physical mode (``Re lam > 0``) does not
    by itself limit the step.  ``step``: a step whose growth to report.
    """
    J = jacobian(fun, t, y)
    eigenvalues = np.linalg.eigvals(J) if J.size else np.zeros(0, dtype=complex)
    lam = eigenvalues
    if not np.all(np.isfinite(lam)):
        return Stability(0.0, math.inf, eigenvalues, 2 * J.shape[0], float(t))
    scale = np.abs(lam).max() if lam.size else 0.0
    lam = lam[np.abs(lam) > 1e-9 * max(scale, 1.0)]
    limit = math.inf
    s = np.linspace(1e-3, 8.0, 8000)  # |h lam| along each ray
    for mu in lam:
        direction = mu / abs(mu)
        bad = _excess(s * direction) > 1 + _TOL
        if not bad.any():
            continue
        i = int(np.argmax(bad))
        lo, hi = (s[i - 1] if i else 0.0), s[i]
        for _ in range(60):  # bisection to the boundary crossing
            mid = 0.5 * (lo + hi)
            if _excess(mid * direction) > 1 + _TOL:
                hi = mid
            else:
                lo = mid
        limit = min(limit, lo / abs(mu))
    growth = float(_excess(step * lam).max()) if (step is not None and lam.size) else 1.0
    return Stability(limit, growth, eigenvalues, 2 * J.shape[0], float(t))


def beyond_boundary(h, k1, k2, k3) -> bool:
    """Whether ``h rho``, ``rho ~ |k3 - k2| / |Y3 - Y2|`` from the two stages at
    ``t + h/2`` (``Y3 - Y2 = h/2 (k2 - k1)``), exceeds :data:`RK4_BOUNDARY`."""
    den = float(np.linalg.norm(k2 - k1))
    num = float(np.linalg.norm(k3 - k2))
    if not (den > 1e-8 * float(np.linalg.norm(k1))):  # no curvature to measure (or NaN)
        return not math.isfinite(num)
    return 2.0 * num > RK4_BOUNDARY * den


def unstable_message(h, t) -> str:
    return (f"Step {h:.3g} is beyond the stability limit of the fixed-step method at "
            f"t = {t:.6g}: the fastest local rate times the step exceeds 2 sqrt(2).")

"""The solve of the dynamical equations ``X*UDOT = Y``.

Where the model declares ``-X`` symmetric positive definite (``SPD``, a mass
matrix) the solve is Cholesky's, LAPACK ``dposv`` on ``(-X) UDOT = -Y``:
backward stable, half the work of LU, and its failure is exactly the loss of
positive definiteness, reported for free at every call.  Otherwise it is LU
with partial pivoting (``dgesv``); a zero pivot, or a change of the sign of
the determinant since the segment started (X passed through a singular
matrix between two calls), stops the run.  The LAPACK wrappers are called
directly: ``numpy.linalg.solve`` spends several microseconds of Python
overhead on a small system.

The condition number is not computed at every call (it costs more than the
solve): :func:`solve_udot` and :func:`condition` give it where the driver
asks, at the start of every segment and at sampled output times, against
:data:`MAX_COND`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import linalg
from scipy.linalg import lapack

from formac.numeric.status import SINGULAR, SUCCESS, NonFinite, Singular

__all__ = ["MAX_COND", "MAX_RESIDUAL", "Solve", "condition", "fast_solver", "solve_udot"]

#: Beyond this condition number the solve loses too many digits to be trusted.
MAX_COND = 1e13
#: A solve whose relative residual exceeds this is not trusted.
MAX_RESIDUAL = 1e-10

_NOT_SPD = "X is singular: -X is not positive definite"


@dataclass
class Solve:
    """Outcome of :func:`solve_udot`.

    Attributes
    ----------
    udot : ndarray
        The solution (zeros when ``status`` is not 0, never NaN).
    status : int
        ``0`` or :data:`formac.numeric.status.SINGULAR`.
    message : str
    cond : float
        2-norm condition number of X (inf when singular or not definite).
    residual : float
        ``|X udot - Y| / (|X| |udot| + |Y|)`` (infinity norms), the normwise
        relative backward error; NaN when not solved.
    """

    udot: np.ndarray
    status: int
    message: str
    cond: float
    residual: float

    @property
    def success(self) -> bool:
        return self.status == SUCCESS


def _factor(X, spd: bool):
    """A factorization of X (Cholesky of -X, or LU), or None if X is singular."""
    try:
        if spd:
            return linalg.cho_factor(-X, lower=True, check_finite=False)
        with warnings.catch_warnings():  # a zero pivot is reported, not warned about
            warnings.simplefilter("ignore", linalg.LinAlgWarning)
            lu = linalg.lu_factor(X, check_finite=False)
    except (linalg.LinAlgError, ValueError):
        return None
    return lu if np.all(np.diag(lu[0]) != 0) else None


def solve_udot(X, Y, spd: bool = True, max_cond: float = MAX_COND,
               max_residual: float = MAX_RESIDUAL) -> Solve:
    """Solve ``X udot = Y`` once, with its condition number and residual, or
    report why not (status SINGULAR and a message starting ``"X is"``)."""
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    n = Y.size
    zeros = np.zeros(n)
    if X.shape != (n, n):
        raise ValueError(f"`X` must have shape ({n}, {n}), got {X.shape}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Y))):
        return Solve(zeros, SINGULAR, "X is not finite (or Y is not)", math.inf, math.nan)
    if n == 0:
        return Solve(zeros, SUCCESS, "solved", 1.0, 0.0)
    factor = _factor(X, spd)
    if factor is None:
        what = _NOT_SPD if spd else "X is singular (a zero pivot)"
        return Solve(zeros, SINGULAR, what, math.inf, math.nan)
    cond = float(np.linalg.cond(X))
    if not math.isfinite(cond) or cond > max_cond:
        return Solve(zeros, SINGULAR, f"X is ill-conditioned: condition number {cond:.3g} > "
                     f"{max_cond:.3g}", cond, math.nan)
    udot = (linalg.cho_solve(factor, -Y, check_finite=False) if spd else
            linalg.lu_solve(factor, Y, check_finite=False))
    scale = np.abs(X).sum(axis=1).max() * np.abs(udot).max() + np.abs(Y).max()
    residual = float(np.abs(X @ udot - Y).max() / scale) if scale > 0 else 0.0
    if not residual <= max_residual:
        return Solve(zeros, SINGULAR, f"X is too ill-conditioned: the solve left a relative "
                     f"residual {residual:.3g} > {max_residual:.3g}", cond, residual)
    return Solve(udot, SUCCESS, "solved", cond, residual)


def condition(X, spd: bool = True) -> float:
    """The 2-norm condition number of X; inf if X is singular or, with
    ``spd``, if -X is not positive definite."""
    X = np.asarray(X, dtype=float)
    if X.size == 0:
        return 1.0
    if not np.all(np.isfinite(X)) or _factor(X, spd) is None:
        return math.inf
    return float(np.linalg.cond(X))


def _finite(X, Y, t) -> None:
    """A failed factorization of a matrix with NaN or inf in it is no singular X."""
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Y))):
        raise NonFinite(t, "X or Y")


def fast_solver(n: int, spd: bool, free=None):
    """``solve(X, Y, t) -> udot`` for one state, as fast as LAPACK allows.

    Parameters
    ----------
    n : int
        Number of speeds (rows of X).
    spd : bool
        Cholesky of -X (else LU).
    free : sequence of int, optional
        The speeds that are not locked: their rows and columns are solved,
        the locked speeds' derivatives are 0.

    The returned function raises :class:`~formac.numeric.status.Singular`
    naming ``t`` when X is singular (or, with ``spd``, -X is not positive
    definite; without it, when the sign of det X has changed since the first
    call: X passed through a singular matrix).
    """
    dposv, dgesv, negative = lapack.dposv, lapack.dgesv, np.negative
    if free is not None and len(free) == n:
        free = None
    reduce = None
    if free is not None:
        rows = np.asarray(free, dtype=int)
        grid = np.ix_(rows, rows)
        zeros = np.zeros(n)

        def reduce(X, Y):
            return np.asarray(X, dtype=float)[grid], np.asarray(Y, dtype=float)[rows]

        def expand(x):
            u = zeros.copy()
            u[rows] = x
            return u

    if spd:
        def solve(X, Y, t):
            if reduce is not None:
                X, Y = reduce(X, Y)
            _, x, info = dposv(negative(X), negative(Y))
            if info:
                _finite(X, Y, t)
                raise Singular(f"{_NOT_SPD} at t = {float(t):.6g} (Cholesky pivot {info})", t)
            return x if reduce is None else expand(x)

        return solve

    sign = [0]  # the sign of det X at the first call

    def solve(X, Y, t):
        if reduce is not None:
            X, Y = reduce(X, Y)
        lu, piv, x, info = dgesv(X, Y)
        if info > 0:
            _finite(X, Y, t)
            raise Singular(f"X is singular at t = {float(t):.6g} (LU pivot {info} is zero)", t)
        s = 1
        for i, (d, p) in enumerate(zip(lu.diagonal().tolist(), piv.tolist(), strict=True)):
            if d != d:  # NaN: X was not finite
                raise NonFinite(t, "X or Y")
            if (d < 0) != (p != i):
                s = -s
        if sign[0] == 0:
            sign[0] = s
        elif s != sign[0]:
            raise Singular(f"X passed through a singular matrix by t = {float(t):.6g} (the sign "
                           "of its determinant changed)", t)
        return x if reduce is None else expand(x)

    return solve

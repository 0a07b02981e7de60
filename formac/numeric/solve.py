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

:func:`batch_solver` solves a whole batch at once (``X`` of shape ``(n, n,
m)``), the same factorizations written element-wise over the batch axis:
each trajectory's solution is computed by the same arithmetic whatever the
other columns hold, and a trajectory whose X is singular is flagged on its
own while the others are solved.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import linalg
from scipy.linalg import lapack

from formac.numeric.status import SINGULAR, SUCCESS, NonFinite, Singular

__all__ = ["MAX_COND", "MAX_RESIDUAL", "BatchSolve", "Solve", "batch_entries", "batch_solver",
           "condition", "fast_solver", "ordered_sum", "singular_message", "solve_udot"]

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
                raise Singular(singular_message(True, t, info), t)
            return x if reduce is None else expand(x)

        return solve

    sign = [0]  # the sign of det X at the first call

    def solve(X, Y, t):
        if reduce is not None:
            X, Y = reduce(X, Y)
        lu, piv, x, info = dgesv(X, Y)
        if info > 0:
            _finite(X, Y, t)
            raise Singular(singular_message(False, t, info), t)
        s = 1
        for i, (d, p) in enumerate(zip(lu.diagonal().tolist(), piv.tolist(), strict=True)):
            if d != d:  # NaN: X was not finite
                raise NonFinite(t, "X or Y")
            if (d < 0) != (p != i):
                s = -s
        if sign[0] == 0:
            sign[0] = s
        elif s != sign[0]:
            raise Singular(singular_message(False, t, 0), t)
        return x if reduce is None else expand(x)

    return solve


def singular_message(spd: bool, t, pivot: int) -> str:
    """Why the solve at ``t`` failed: the Cholesky or LU ``pivot`` (1-based) that
    failed, or (LU, pivot 0) the sign of det X that changed."""
    if spd:
        return f"{_NOT_SPD} at t = {float(t):.6g} (Cholesky pivot {pivot})"
    if pivot:
        return f"X is singular at t = {float(t):.6g} (LU pivot {pivot} is zero)"
    return (f"X passed through a singular matrix by t = {float(t):.6g} (the sign of its "
            "determinant changed)")


@dataclass
class BatchSolve:
    """Outcome of a batched solve (:func:`batch_solver`).

    Attributes
    ----------
    udot : ndarray, shape (n, m)
        The solutions (zeros in the columns that failed).
    pivot : ndarray of int, shape (m,)
        0 where solved, else the 1-based pivot that failed (Cholesky: -X is
        not positive definite; LU: a zero pivot), -1 where X is not finite.
    sign : ndarray of int, shape (m,)
        LU: the sign of det X of each column (0 where it failed); Cholesky: 1.
    """

    udot: np.ndarray
    pivot: np.ndarray
    sign: np.ndarray


def batch_entries(X, Y, m, grid=None, rows=None):
    """X and Y as float arrays of shapes (k, k, m) and (k, m): the free rows only."""
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    if X.ndim == 2:  # the same X for the whole batch
        X = X[:, :, None]
    if Y.ndim == 1:
        Y = Y[:, None]
    if grid is not None:
        X, Y = X[grid], Y[rows]
    if X.shape[2:] != (m,):
        X = np.broadcast_to(X, (*X.shape[:2], m))
    if Y.shape[1:] != (m,):
        Y = np.broadcast_to(Y, (*Y.shape[:1], m))
    return X, Y


def ordered_sum(a) -> np.ndarray:
    """``a[0] + a[1] + ...`` over the first axis, added in that order.

    numpy reduces a leading axis row by row (``out = a[0]; out += a[1] ...``),
    except when each row is a single number: then the rows are one
    contiguous run, which numpy sums pairwise; that case is added here one
    row at a time, so a batch of one rounds as every other batch does."""
    if a.shape[0] > 1 and a[0].size == 1:
        out = a[0].copy()
        for row in a[1:]:
            out += row
        return out
    return np.add.reduce(a, axis=0)


def _cholesky(X, Y, pivot):
    """Solve ``(-X) x = (-Y)`` column by column of the batch axis (-X symmetric
    positive definite, shape (k, k, m); only its lower triangle is read);
    ``pivot`` gets the 1-based failing pivot (the column's ``x`` is then not
    finite, or meaningless: the caller zeroes it).

    The operations are LAPACK's (``dpotf2``, ``dpotrs``) on -X: a pivot is
    its entry less the sum of the squares before it, a column is scaled by
    the pivot's reciprocal, the triangular solves multiply by the
    reciprocals of the diagonal; the sums are added in column order
    (:func:`ordered_sum`).  The signs are carried along rather than -X formed
    (rounding to nearest is symmetric: ``-a - b`` is ``-(a + b)`` to the
    bit).  ``LT[c, r]`` holds ``L[r, c]``, so that the entries a sum runs
    over are one leading axis."""
    k, m = X.shape[0], X.shape[2]
    LT = np.empty(X.shape)
    inv = np.empty((k, m))
    D = np.empty((k, m))
    for j in range(k):
        d = np.negative(X[j, j], out=D[j])
        if j:
            row = LT[:j, j]  # L[j, :j]
            d -= ordered_sum(row * row)
        ljj = np.sqrt(d)
        LT[j, j] = ljj
        np.divide(1.0, ljj, out=inv[j])
        if j + 1 < k:
            terms = np.empty((j + 1, k - j - 1, m))  # minus the column of -X, then L's products
            terms[0] = X[j + 1:, j]
            if j:
                np.multiply(LT[:j, j + 1:], LT[:j, j][:, None], out=terms[1:])
            np.multiply(ordered_sum(terms), -inv[j], out=LT[j, j + 1:])
    bad = ~(D > 0)  # (NaN too)
    failed = bad.any(axis=0) & (pivot == 0)
    if failed.any():
        pivot[failed] = np.argmax(bad[:, failed], axis=0) + 1
    x = np.negative(Y)
    for j in range(k):  # L z = -Y
        x[j] *= inv[j]
        x[j + 1:] -= LT[j, j + 1:] * x[j]
    for j in range(k - 1, -1, -1):  # L' x = z
        x[j] *= inv[j]
        x[:j] -= LT[:j, j] * x[j]
    return x


def _lu(A, b, pivot, sign):
    """Solve ``A x = b`` by LU with partial pivoting, column by column of the
    batch axis; ``pivot`` gets the 1-based zero pivot, ``sign`` the sign of det A."""
    k, _, m = A.shape
    A = A.copy()
    x = b.copy()
    cols = np.arange(m)
    for j in range(k):
        p = j + np.argmax(np.abs(A[j:, j]), axis=0)
        swap = p != j
        if swap.any():
            sign[swap] = -sign[swap]
            c, r = cols[swap], p[swap]
            row = A[j][:, c].copy()
            A[j][:, c] = A[r, :, c].T
            A[r, :, c] = row.T
            xr = x[j, c].copy()
            x[j, c] = x[r, c]
            x[r, c] = xr
        d = A[j, j]
        zero = d == 0
        if zero.any():
            pivot[zero & (pivot == 0)] = j + 1
            d = np.where(zero, 1.0, d)
            A[j, j] = d
        sign[d < 0] = -sign[d < 0]
        low = A[j + 1:, j] / d
        A[j + 1:, j + 1:] -= low[:, None] * A[j, j + 1:][None]
        x[j + 1:] -= low * x[j]
    for j in range(k - 1, -1, -1):
        x[j] /= A[j, j]
        x[:j] -= A[:j, j] * x[j]
    return x


def batch_solver(n: int, spd: bool, free=None):
    """``solve(X, Y) -> BatchSolve`` for a batch: X of shape (n, n, m) (entries
    may be scalars broadcast over the batch), Y of shape (n, m).

    Cholesky of -X where ``spd`` (its failure: -X is not positive definite),
    else LU with partial pivoting; ``free``: the speeds that are not locked
    (the locked speeds' derivatives are 0).  Every column is solved by the
    same operations whatever the other columns hold.
    """
    if free is not None and len(free) == n:
        free = None
    rows = None if free is None else np.asarray(free, dtype=int)
    grid = None if rows is None else np.ix_(rows, rows)

    def solve(X, Y, m: int) -> BatchSolve:
        Xf, Yf = batch_entries(X, Y, m, grid, rows)
        pivot = np.zeros(m, dtype=int)
        k = Xf.shape[0]
        with np.errstate(all="ignore"):
            if k == 0:
                x, sign = np.zeros((0, m)), np.ones(m, dtype=int)
            elif spd:
                x, sign = _cholesky(Xf, Yf, pivot), np.ones(m, dtype=int)
            else:
                sign = np.ones(m, dtype=int)
                x = _lu(Xf, Yf, pivot, sign)
            # non-finite X or Y: one sum per column finds the suspects (a NaN or an
            # infinity in X makes its sum non-finite), the entries tell
            total = np.add.reduce(Xf.reshape(k * k, m), axis=0) if k else np.zeros(m)
            suspect = np.flatnonzero(~np.isfinite(total) | ~np.isfinite(x).all(axis=0))
        if suspect.size:
            finite = (np.isfinite(Xf[:, :, suspect]).all(axis=(0, 1))
                      & np.isfinite(Yf[:, suspect]).all(axis=0))
            pivot[suspect[~finite]] = -1
        failed = pivot != 0
        if failed.any():
            x[:, failed] = 0.0
            sign[failed] = 0
        if rows is not None:
            u = np.zeros((n, m))
            u[rows] = x
            x = u
        return BatchSolve(x, pivot, sign)

    return solve

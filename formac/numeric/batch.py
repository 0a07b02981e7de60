"""Many trajectories in lockstep: the batched integrators and the batched simulation.

:func:`integrate_batch` steps ``m`` trajectories at once, each a column of a
state array of shape ``(n, m)``, with a right-hand side that evaluates every
column in one call (a model's generated code on arrays, through
:class:`ModelSystem`).  Methods (:data:`BATCH_METHODS`):

``DOP853``, ``RK45``
    SciPy's embedded pairs (their own tableaux, read from SciPy's classes),
    with **per-trajectory** step sizes and error control: each column has
    its own ``t``, step, error norm and step-size controller, those of
    SciPy's ``RungeKutta`` (the same initial step, the same safety factor
    0.9, factor limits 0.2 and 10, the same norm), so a column's accepted
    steps are those of the one-at-a-time run of the same state (the same
    integrals carried: they are in the error norm) up to rounding.  Not to
    the bit: SciPy's stage sums are BLAS dot products (fused multiply-adds,
    blocked), here they are written out in stage order, and the one-state
    solve is LAPACK's blocked Cholesky; the error estimate is a sum of
    stages that cancels to about 1e-9 of them, so these last-bit
    differences move a step by up to about 1e-5 of itself after a few
    steps.  The count of steps and right-hand sides stays the same (the
    paper's rotor at rtol 1e-8 over 100 s: 354 to 372 steps, none apart) and
    the states agree far inside the tolerance.  A column whose step is
    rejected tries again in the next round while the others go on.
``RK4``
    The classical fixed-step method (every column takes the same steps), with
    the per-step ``h rho`` stability guard of the one-at-a-time run.

As in the one-at-a-time driver (:mod:`formac.numeric.driver`) the quaternion
blocks are projected back to unit norm after every accepted step (and the
derivative at the step's end recomputed, as SciPy's solvers are resynced),
a stage that meets a singular X shortens that column's step (down to 1e-10
t) so the run stops where X becomes singular, output times are sampled from
each step's dense output, and every failure becomes that column's status
and message (:mod:`formac.numeric.status`): the column is then masked, the
others go on.

No column's arithmetic depends on the others: the right-hand side and the
solve of ``X*UDOT = Y`` are element-wise over the batch, sums over stages
and states are written out in a fixed order (no BLAS reduction, no
batch-wide step size or norm), so a trajectory gives bit-identical results
in any batch.

:func:`simulate_batch` is :func:`formac.numeric.simulate.simulate` for a
batch of parameter sets and initial states: the run split at the schedules'
breakpoints, the condition guard at the start of every segment and at the
sampled output times, the drift guard; the samples go to an observer (the
sweep's collectors keep only what they need, so memory is bounded by the
batch, not by the output times) or are kept when asked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np
from scipy.integrate import DOP853, RK45

from formac.numeric import validate
from formac.numeric.integrators import hermite_basis
from formac.numeric.quaternion import Blocks
from formac.numeric.result import relative_change
from formac.numeric.solve import (
    MAX_COND,
    MAX_RESIDUAL,
    batch_entries,
    batch_solver,
    singular_message,
)
from formac.numeric.stability import beyond_boundary_batch, unstable_message
from formac.numeric.status import (
    DONE,
    INVARIANT_DRIFT,
    NON_FINITE,
    SINGULAR,
    SOLVER_FAILED,
    SUCCESS,
    UNSTABLE_STEP,
    NonFinite,
)

__all__ = ["BATCH_METHODS", "BatchResult", "BatchRun", "ModelSystem", "batch_conditions",
           "batch_options", "integrate_batch", "simulate_batch"]

#: SciPy's step-size controller (scipy.integrate._ivp.rk)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
TOO_SMALL_STEP = "Required step size is less than spacing between numbers."


@dataclass(frozen=True)
class _Tableau:
    """An explicit embedded Runge-Kutta pair, as SciPy defines it."""

    name: str
    solver: type

    @property
    def stages(self) -> int:
        return self.solver.n_stages


#: The methods of the batched integrator.
BATCH_METHODS = {"DOP853": _Tableau("DOP853", DOP853), "RK45": _Tableau("RK45", RK45),
                 "RK4": None}


def _combine(coefficients, K, upto=None):
    """``sum_j c_j K[j]`` over the stages, in stage order, zero coefficients left
    out (``K`` of shape (stages, n, m))."""
    out = None
    for j, c in enumerate(coefficients[:upto] if upto is not None else coefficients):
        if c == 0:
            continue
        if out is None:
            out = c * K[j]
        else:
            out += c * K[j]
    return np.zeros(K.shape[1:]) if out is None else out


def _squares(e) -> np.ndarray:
    """``sum_i e[i]**2`` over the rows of ``e`` (shape (n, m)), row by row."""
    out = e[0] * e[0]
    for i in range(1, e.shape[0]):
        out = out + e[i] * e[i]
    return out


def _norm(e) -> np.ndarray:
    """SciPy's RMS norm of each column."""
    return np.sqrt(_squares(e)) / e.shape[0] ** 0.5


@dataclass
class BatchRun:
    """Outcome of :func:`integrate_batch`, one entry per column.

    Attributes
    ----------
    t : ndarray, shape (m,)
        The last accepted time of each column.
    y : ndarray, shape (n, m)
        The state there (projected).
    status : ndarray of int, shape (m,)
        :data:`formac.numeric.status.STATUS`.
    message : list of str
    nfev, steps : ndarray of int, shape (m,)
        Right-hand sides evaluated, steps accepted.
    samples : ndarray, shape (n, m, k), or None
        The states at ``t_eval`` (NaN where a column did not get there), when
        kept.
    reached : ndarray of int, shape (m,)
        How many output times each column reached.
    """

    t: np.ndarray
    y: np.ndarray
    status: np.ndarray
    message: list
    nfev: np.ndarray
    steps: np.ndarray
    reached: np.ndarray
    samples: np.ndarray | None = None
    active: np.ndarray = field(default=None, repr=False)

    def stop(self, cols, codes, messages) -> None:
        """End the columns ``cols`` with their status ``codes`` and ``messages``."""
        for c, code, msg in zip(np.asarray(cols).tolist(), np.asarray(codes).tolist(), messages,
                                strict=True):
            self.status[c] = code
            self.message[c] = msg
            self.active[c] = False

    @property
    def success(self) -> np.ndarray:
        return self.status == SUCCESS


class _Sink:
    """The samples at ``t_eval``: handed to ``observe(cols, k, t, y)`` and/or kept."""

    def __init__(self, t_eval, run: BatchRun, observe, blocks: Blocks, keep: bool, n: int,
                 m: int) -> None:
        self.t_eval = t_eval
        self.run = run
        self.observe = observe
        self.blocks = blocks
        if keep:
            run.samples = np.full((n, m, t_eval.size), np.nan)

    def count(self, t) -> np.ndarray:
        """How many output times lie at or before each ``t``."""
        return np.searchsorted(self.t_eval, t, side="right")

    def put(self, cols, k, y, normalize: bool = True) -> None:
        if self.blocks and normalize:
            y = self.blocks.normalize(y, copy=False)
        if self.run.samples is not None:
            self.run.samples[:, cols, k] = y
        self.run.reached[cols] = k + 1
        if self.observe is not None:
            self.observe(cols, k, self.t_eval[k], y)

    def start(self, cols, t0, y0) -> None:
        """Every output time at or before ``t0`` is the initial state."""
        for k in range(int(self.count(t0))):
            if k >= self.run.reached[cols].min():
                sel = self.run.reached[cols] <= k
                self.put(cols[sel], np.full(int(sel.sum()), k), y0[:, sel].copy(),
                         normalize=False)

    def dense(self, cols, t_new, build) -> None:
        """The output times each accepted column's step covers: ``build(need)``
        (``need`` a mask over ``cols``) makes the dense output of those columns'
        steps, once, as ``evaluate(sel, times) -> y`` (``sel`` a mask over them)."""
        upto = self.count(t_new)
        first = self.run.reached[cols]
        todo = upto - first
        need = todo > 0
        if not need.any():
            return
        evaluate = build(need)
        cols, first, todo = cols[need], first[need], todo[need]
        c = 0
        while True:
            sel = todo > c
            if not sel.any():
                return
            k = first[sel] + c
            self.put(cols[sel], k, evaluate(sel, self.t_eval[k]))
            c += 1


def _call(fun, t, y, cols):
    """``fun(t, y, cols)`` as ``(value, codes, messages)``: a plain function's
    non-finite columns get NON_FINITE."""
    out = fun(t, y, cols)
    if isinstance(out, tuple):
        return out
    value = np.asarray(out, dtype=float)
    codes = np.where(np.isfinite(value).all(axis=0), SUCCESS, NON_FINITE)
    return value, codes, _messages(codes, t)


def _messages(codes, t) -> dict:
    tt = np.broadcast_to(np.asarray(t, dtype=float), codes.shape)
    return {int(i): NonFinite(float(tt[i]), "The derivative").message
            for i in np.flatnonzero(codes)}


class _Counter:
    """Right-hand sides on the columns ``cols`` (nfev counted per column)."""

    def __init__(self, fun, run: BatchRun) -> None:
        self.fun, self.run = fun, run

    def __call__(self, t, y, cols):
        self.run.nfev[cols] += 1
        return _call(self.fun, t, y, cols)


def _first_failures(codes, messages, stage_codes, stage_messages) -> None:
    """Keep each column's first failure."""
    new = (codes == 0) & (stage_codes != 0)
    if new.any():
        codes[new] = stage_codes[new]
        for i in np.flatnonzero(new).tolist():
            messages[i] = stage_messages[i]


def _initial_step(fun, t0, y0, f0, t1, cols, order, rtol, atol):
    """SciPy's ``select_initial_step``, column by column."""
    interval = t1 - t0
    scale = atol + np.abs(y0) * rtol
    d0, d1 = _norm(y0 / scale), _norm(f0 / scale)
    h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / np.where(d1 > 0, d1, 1.0))
    h0 = np.minimum(h0, interval)
    y1 = y0 + h0 * f0
    f1, codes, messages = fun(t0 + h0, y1, cols)
    d2 = _norm((f1 - f0) / scale) / h0
    with np.errstate(divide="ignore"):
        h1 = np.where((d1 <= 1e-15) & (d2 <= 1e-15), np.maximum(1e-6, h0 * 1e-3),
                      (0.01 / np.maximum(d1, d2)) ** (1 / (order + 1)))
    return np.minimum(np.minimum(100 * h0, h1), interval), codes, messages


def _adaptive(tab: _Tableau, fun, t0, t1, y, run: BatchRun, sink: _Sink, rtol, atol,
              blocks: Blocks, project: bool, advance=None) -> None:
    """The embedded pair ``tab`` on every active column (see the module docstring)."""
    S = tab.stages
    solver = tab.solver
    A, B, C = solver.A, solver.B, solver.C
    dop = solver is DOP853
    exponent = -1 / (solver.error_estimator_order + 1)
    n, m = y.shape
    atol = atol if np.ndim(atol) == 0 else np.asarray(atol)[:, None]
    t = np.full(m, float(t0))
    f = np.zeros((n, m))
    h_abs = np.zeros(m)
    h_loc = np.zeros(m)
    fresh = np.ones(m, dtype=bool)  # a new step starts (SciPy's step())
    rejected = np.zeros(m, dtype=bool)
    cols = np.flatnonzero(run.active)
    sink.start(cols, t0, y[:, cols])
    f0, codes, msgs = fun(t[cols], y[:, cols], cols)
    if codes.any():
        bad = np.flatnonzero(codes)
        run.stop(cols[bad], codes[bad], [msgs[i] for i in bad.tolist()])
        keep = codes == 0
        cols, f0 = cols[keep], f0[:, keep]
    f[:, cols] = f0
    if cols.size:
        h0, codes, msgs = _initial_step(fun, t[cols], y[:, cols], f0, t1, cols,
                                        solver.error_estimator_order, rtol,
                                        atol)
        h_abs[cols] = h0
        if codes.any():
            bad = np.flatnonzero(codes)
            run.stop(cols[bad], codes[bad], [msgs[i] for i in bad.tolist()])
    K = None
    while True:
        cols = np.flatnonzero(run.active)
        if not cols.size:
            return
        if advance is not None:
            advance(run)
        ti = t[cols]
        min_step = 10 * np.abs(np.nextafter(ti, np.inf) - ti)
        hs = h_abs[cols]
        clipped = np.where(hs < min_step, min_step, hs)
        hl = np.where(fresh[cols], clipped, h_loc[cols])
        small = hl < min_step
        if small.any():
            run.stop(cols[small], np.full(int(small.sum()), SOLVER_FAILED),
                     [TOO_SMALL_STEP] * int(small.sum()))
            cols, ti, hl = cols[~small], ti[~small], hl[~small]
            if not cols.size:
                continue
        yi = y[:, cols]
        t_new = ti + hl
        t_new = np.where(t_new > t1, t1, t_new)
        h = t_new - ti
        hl = np.abs(h)
        mi = cols.size
        if K is None or K.shape[2] != mi:
            K = np.empty((16 if dop else S + 1, n, mi))
        K[0] = f[:, cols]
        codes = np.zeros(mi, dtype=int)
        messages: dict = {}
        for s in range(1, S):
            dy = _combine(A[s], K, s) * h
            K[s], c, msg = fun(ti + C[s] * h, yi + dy, cols)
            _first_failures(codes, messages, c, msg)
        y_new = yi + h * _combine(B, K, S)
        K[S], c, msg = fun(t_new, y_new, cols)
        _first_failures(codes, messages, c, msg)
        finite = np.isfinite(y_new).all(axis=0)
        if not finite.all():
            nf = (~finite) & (codes == 0)
            codes[nf] = NON_FINITE
            for i in np.flatnonzero(nf).tolist():
                messages[i] = f"The state became non-finite at t = {t_new[i]:.6g}."
        ok = codes == 0
        if not ok.all():
            _stage_failures(cols, codes, messages, ti, h_abs, fresh, rejected, run)
        scale = atol + np.maximum(np.abs(yi), np.abs(y_new)) * rtol
        with np.errstate(all="ignore"):
            if dop:
                e5 = _squares(_combine(solver.E5, K, S + 1) / scale)
                e3 = _squares(_combine(solver.E3, K, S + 1) / scale)
                denom = e5 + 0.01 * e3
                err = np.where((e5 == 0) & (e3 == 0), 0.0,
                               np.abs(h) * e5 / np.sqrt(denom * n))
            else:
                err = _norm(_combine(solver.E, K, S + 1) * h / scale)
            grow = SAFETY * err ** exponent
        accept = ok & (err < 1)
        reject = ok & ~accept
        if reject.any():
            rc = cols[reject]
            h_loc[rc] = hl[reject] * np.where(grow[reject] > MIN_FACTOR, grow[reject], MIN_FACTOR)
            rejected[rc] = True
            fresh[rc] = False
        if not accept.any():
            continue
        factor = np.where(err == 0, MAX_FACTOR, np.where(grow < MAX_FACTOR, grow, MAX_FACTOR))
        factor = np.where(rejected[cols] & (factor > 1), 1.0, factor)
        ac = cols[accept]
        sel = np.flatnonzero(accept)
        ya, fa = y_new[:, sel], K[S][:, sel]

        def build(need, sel=sel, ac=ac, K=K, ti=ti, h=h, yi=yi, y_new=y_new):
            use = sel[need]
            return _dense(solver, fun, K[:, :, use], ti[use], h[use], yi[:, use],
                          y_new[:, use], K[S][:, use], ac[need], run)

        sink.dense(ac, t_new[sel], build)
        t[ac] = t_new[sel]
        h_abs[ac] = hl[sel] * factor[sel]
        fresh[ac] = True
        rejected[ac] = False
        run.steps[ac] += 1
        if project and blocks:
            ya = blocks.normalize(ya)
            fa, c, msg = fun(t_new[sel], ya, ac)
            if c.any():
                bad = np.flatnonzero(c)
                run.stop(ac[bad], c[bad], [msg[i] for i in bad.tolist()])
        y[:, ac] = ya
        f[:, ac] = fa
        run.t[ac] = t[ac]
        done = (t_new[sel] >= t1) & run.active[ac]
        if done.any():
            dc = ac[done]
            run.stop(dc, np.zeros(dc.size, dtype=int), [DONE] * int(dc.size))


def _stage_failures(cols, codes, messages, ti, h_abs, fresh, rejected, run) -> None:
    """Columns whose step met a failure: a singular X shortens the step (down
    to 1e-10 t), anything else ends the column."""
    for i in np.flatnonzero(codes).tolist():
        c = int(cols[i])
        if codes[i] == SINGULAR and h_abs[c] > 1e-10 * max(1.0, abs(float(ti[i]))):
            h_abs[c] *= 0.25
            fresh[c] = True
            rejected[c] = False
            continue
        run.stop([c], [int(codes[i])], [messages[i]])


def _dense(solver, fun, K, t_old, h, y_old, y_new, f_new, cols, run):
    """SciPy's dense output of the accepted steps of the columns ``cols``:
    ``evaluate(sel, times)`` at one time per column of ``sel`` (a mask)."""
    if solver is DOP853:
        S = solver.n_stages
        for s, (a, c) in enumerate(zip(solver.A_EXTRA, solver.C_EXTRA, strict=True),
                                   start=S + 1):
            dy = _combine(a, K, s) * h
            K[s], codes, msgs = fun(t_old + c * h, y_old + dy, cols)
            if codes.any():  # (an extra stage at a singular X: the column stops there)
                bad = np.flatnonzero(codes)
                run.stop(cols[bad], codes[bad], [msgs[i] for i in bad.tolist()])
        f_old = K[0]
        delta = y_new - y_old
        F = [delta, h * f_old - delta, 2 * delta - h * (f_new + f_old)]
        F += [h * _combine(d, K) for d in solver.D]

        def evaluate(sel, times):
            x = (times - t_old[sel]) / h[sel]
            y = np.zeros((y_old.shape[0], x.size))
            for i, Fi in enumerate(reversed(F)):
                y += Fi[:, sel]
                if i % 2 == 0:
                    y *= x
                else:
                    y *= 1 - x
            return y + y_old[:, sel]

        return evaluate
    Q = [_combine(solver.P[:, r], K, solver.n_stages + 1) for r in range(solver.P.shape[1])]

    def evaluate(sel, times):
        x = (times - t_old[sel]) / h[sel]
        p, y = x, None
        for r, q in enumerate(Q):
            if r:
                p = p * x
            term = q[:, sel] * p
            y = term if y is None else y + term
        return h[sel] * y + y_old[:, sel]

    return evaluate


def _hermite(t_old, h, y_old, f_old, y_new, f_new):
    """The cubic Hermite interpolant of a fixed step (as
    :class:`formac.numeric.integrators.Hermite`), ``evaluate(sel, times)``."""
    def evaluate(sel, times):
        h00, h10, h01, h11 = hermite_basis((times - t_old) / h)
        return (y_old[:, sel] * h00 + (h * f_old[:, sel]) * h10 + y_new[:, sel] * h01
                + (h * f_new[:, sel]) * h11)

    return evaluate


def _rk4(fun, t0, t1, step, y, run: BatchRun, sink: _Sink, blocks: Blocks, project: bool,
         check_stability: bool, advance=None) -> None:
    """The classical RK4 with the fixed ``step`` (the last step shortened to end
    at ``t1``) on every active column, as :class:`formac.numeric.integrators.RK4`."""
    steps = max(1, math.ceil((t1 - t0) / step - 1e-9))
    cols = np.flatnonzero(run.active)
    sink.start(cols, t0, y[:, cols])
    if project and blocks:
        y[:, cols] = blocks.normalize(y[:, cols])
    f = np.zeros_like(y)
    fc, codes, msgs = fun(np.full(cols.size, float(t0)), y[:, cols], cols)
    f[:, cols] = fc
    _end(run, cols, codes, msgs)
    t = float(t0)
    for k in range(steps):
        cols = np.flatnonzero(run.active)
        if not cols.size:
            return
        if advance is not None:
            advance(run)
        t_new = t1 if k + 1 >= steps else t0 + (k + 1) * step
        h = t_new - t
        yi, k1 = y[:, cols], f[:, cols]
        tt = np.full(cols.size, t)
        codes = np.zeros(cols.size, dtype=int)
        messages: dict = {}
        with np.errstate(all="ignore"):
            k2, c, msg = fun(tt + h / 2, yi + h / 2 * k1, cols)
            _first_failures(codes, messages, c, msg)
            k3, c, msg = fun(tt + h / 2, yi + h / 2 * k2, cols)
            _first_failures(codes, messages, c, msg)
            if check_stability:
                far = beyond_boundary_batch(h, k1, k2, k3) & (codes == 0)
                codes[far] = UNSTABLE_STEP
                for i in np.flatnonzero(far).tolist():
                    messages[i] = unstable_message(h, t)
            k4, c, msg = fun(tt + h, yi + h * k3, cols)
            _first_failures(codes, messages, c, msg)
            y_new = yi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        nf = ~np.isfinite(y_new).all(axis=0) & (codes == 0)
        codes[nf] = NON_FINITE
        for i in np.flatnonzero(nf).tolist():
            messages[i] = NonFinite(t_new).message
        if project and blocks:
            y_new = blocks.normalize(y_new, copy=False)
        ok = codes == 0
        f_new, c, msg = fun(np.full(cols.size, float(t_new)), y_new, cols)
        _first_failures(codes, messages, np.where(ok, c, 0), msg)
        ok = codes == 0
        _end(run, cols, codes, messages)
        sel = np.flatnonzero(ok)
        ac = cols[sel]
        if ac.size:
            yo, fo, yn, fn = yi[:, sel], k1[:, sel], y_new[:, sel], f_new[:, sel]

            def build(need, yo=yo, fo=fo, yn=yn, fn=fn, t=t, h=h):
                return _hermite(t, h, yo[:, need], fo[:, need], yn[:, need], fn[:, need])

            sink.dense(ac, np.full(ac.size, float(t_new)), build)
            y[:, ac] = yn
            f[:, ac] = fn
            run.t[ac] = t_new
            run.steps[ac] += 1
        t = t_new
    cols = np.flatnonzero(run.active)
    run.stop(cols, np.zeros(cols.size, dtype=int), [DONE] * int(cols.size))


def _end(run: BatchRun, cols, codes, messages) -> None:
    bad = np.flatnonzero(codes)
    if bad.size:
        run.stop(cols[bad], codes[bad], [messages[i] for i in bad.tolist()])


def integrate_batch(fun, t_span, y0, method: str = "DOP853", *, rtol: float = 1e-10,
                    atol=1e-12, step: float | None = None, t_eval=None, quaternions=(),
                    project: bool = True, check_stability: bool = True, observe=None,
                    keep: bool = False, active=None, advance=None) -> BatchRun:
    """Integrate the columns of ``y0`` (shape (n, m)) over ``t_span`` in lockstep.

    Parameters
    ----------
    fun : callable
        ``fun(t, y, cols)``: ``t`` of shape (k,), ``y`` of shape (n, k), the
        columns ``cols`` (indices into the batch, for per-column parameters);
        returns the derivatives (n, k), or ``(derivatives, codes, messages)``
        with ``codes`` the status of each column (0 where it is fine) and
        ``messages`` ``{position: message}`` of those that are not
        (:class:`ModelSystem`).
    t_span : 2-sequence of float
        ``(t0, t1)``, ``t0 < t1``, the same for every column.
    method : str
        A key of :data:`BATCH_METHODS`.
    rtol, atol, step, t_eval, quaternions, project
        As :func:`formac.numeric.driver.integrate`.
    check_stability : bool
        ``RK4``: stop a column with status -4 before a step beyond the
        stability boundary (its ``h rho`` estimate).
    observe : callable, optional
        ``observe(cols, k, t, y)`` with the states ``y`` (n, len(cols)) of the
        columns ``cols`` at the output times ``t_eval[k]``.
    keep : bool
        Keep every sample in :attr:`BatchRun.samples`.
    active : array of bool, optional
        The columns to integrate (default all).
    advance : callable, optional
        ``advance(run)`` before every round of steps, with the
        :class:`BatchRun` so far (its ``t``, ``status``, ``active``): to
        follow the run; it must not change it.

    Returns
    -------
    BatchRun
    """
    if method not in BATCH_METHODS:
        raise ValueError(f"`method` must be one of {', '.join(BATCH_METHODS)} for a batch; "
                         f"got {method!r}")
    fixed = BATCH_METHODS[method] is None
    if fixed:
        step = validate.number("step", step, positive=True)
    elif step is not None:
        raise ValueError(f"`step` is only used by the fixed-step method RK4, not {method}")
    t0, t1 = validate.span(t_span)
    y = np.array(y0, dtype=float)
    if y.ndim != 2 or y.shape[0] == 0 or not np.all(np.isfinite(y)):
        raise ValueError("`y0` must be a finite array of shape (n, m), a state per column")
    n, m = y.shape
    validate.number("rtol", rtol, positive=True)
    atol = validate.atol_value(atol, n)
    t_eval = np.zeros(0) if t_eval is None else validate.sample_times("t_eval", t_eval, t0, t1)
    blocks = Blocks(quaternions, n)
    validate.callable_or_none("observe", observe)
    validate.callable_or_none("advance", advance)
    act = np.ones(m, dtype=bool) if active is None else np.array(active, dtype=bool)
    run = BatchRun(np.full(m, t0), y, np.zeros(m, dtype=int), [DONE] * m,
                   np.zeros(m, dtype=int), np.zeros(m, dtype=int), np.zeros(m, dtype=int),
                   active=act.copy())
    sink = _Sink(t_eval, run, observe, blocks if project else Blocks(), keep, n, m)
    counted = _Counter(fun, run)
    if fixed:
        _rk4(counted, t0, t1, step, y, run, sink, blocks, project, check_stability, advance)
    else:
        _adaptive(BATCH_METHODS[method], counted, t0, t1, y, run, sink, rtol, atol, blocks,
                  project, advance)
    return run


class ModelSystem:
    """A model's first-order system for a batch: ``system(t, y, cols)``.

    Parameters
    ----------
    model : formac.numeric.model.Model
    params : list
        One entry per parameter: a float (the same for every column) or an
        array of shape (m,).
    m : int
        The batch's size.
    rows : sequence of int
        The integrals carried as states.
    dynamic : sequence of (positions, g)
        Scheduled parameters: ``g(t)`` the values at the positions (t an array).
    """

    def __init__(self, model, params, m: int, rows=(), dynamic=()) -> None:
        self.model = model
        self.spd = model.spd
        solve = batch_solver(len(model.speeds), model.spd, model.free if model.locked else None)
        self.f = model.code.batch_function(solve, rows)
        self.params = list(params)
        self.dynamic = tuple(dynamic)
        self.sign = np.zeros(m, dtype=int)  # LU: det X's sign at the first solve
        self._cols = None
        self._p = None

    def at(self, cols) -> list:
        """The parameters of the columns ``cols`` (floats stay floats)."""
        if cols is not self._cols:
            self._cols = cols
            self._p = [v if np.ndim(v) == 0 else v[cols] for v in self.params]
        return self._p

    def __call__(self, t, y, cols):
        p = self.at(cols)
        if self.dynamic:
            p = list(p)
            for pos, g in self.dynamic:
                for k, v in zip(pos, g(t), strict=True):
                    p[k] = v
        value, pivot, sign = self.f(t, y, p)
        codes = np.zeros(y.shape[1], dtype=int)
        finite = np.isfinite(value).all(axis=0)
        if not self.spd:
            first = self.sign[cols]
            changed = (pivot == 0) & (first != 0) & (sign != first)
            new = (pivot == 0) & (first == 0)
            if new.any():
                self.sign[cols[new]] = sign[new]
        else:
            changed = np.zeros(y.shape[1], dtype=bool)
        codes[~finite | (pivot < 0)] = NON_FINITE
        codes[(pivot > 0) | changed] = SINGULAR
        messages = {}
        if codes.any():
            tt = np.broadcast_to(np.asarray(t, dtype=float), codes.shape)
            for i in np.flatnonzero(codes).tolist():
                ti = float(tt[i])
                if pivot[i] < 0:
                    messages[i] = NonFinite(ti, "X or Y").message
                elif codes[i] == SINGULAR:
                    messages[i] = singular_message(self.spd, ti, int(pivot[i]))
                else:
                    messages[i] = NonFinite(ti).message
        return value, codes, messages


def batch_conditions(model, t, y, params, max_cond: float = MAX_COND):
    """``(cond, messages)`` at the states ``y`` (n, m): the 2-norm condition
    numbers of X (inf where singular, or where -X is not positive definite),
    and ``{column: message}`` where :func:`formac.numeric.solve.solve_udot`
    would refuse the solve (not definite, singular, ill-conditioned, too large
    a residual), with its message."""
    m = y.shape[1]
    with np.errstate(all="ignore"):
        X, Y, _, _ = model.code.batch_rhs(t, y, params)
        free = list(model.free)
        X, Y = batch_entries(X, Y, m, np.ix_(free, free), free) if model.locked else \
            batch_entries(X, Y, m)
        k = X.shape[0]
        s = batch_solver(k, model.spd)(X, Y, m)
        cond = np.full(m, math.inf)
        ok = s.pivot == 0
        if k == 0:
            cond[ok] = 1.0
        elif ok.any():
            cond[ok] = np.linalg.cond(np.moveaxis(X, 2, 0)[ok])
        residual = _residual(X, Y, s.udot) if k else np.zeros(m)
    messages = {}
    for i in range(m):
        if s.pivot[i] < 0:
            messages[i] = "X is not finite (or Y is not)"
        elif s.pivot[i] > 0:
            messages[i] = ("X is singular: -X is not positive definite" if model.spd
                           else "X is singular (a zero pivot)")
        elif not (math.isfinite(cond[i]) and cond[i] <= max_cond):
            messages[i] = (f"X is ill-conditioned: condition number {cond[i]:.3g} > "
                           f"{max_cond:.3g}")
        elif not residual[i] <= MAX_RESIDUAL:
            messages[i] = (f"X is too ill-conditioned: the solve left a relative residual "
                           f"{residual[i]:.3g} > {MAX_RESIDUAL:.3g}")
    return cond, messages


def _residual(X, Y, u) -> np.ndarray:
    """``|X u - Y| / (|X| |u| + |Y|)`` (infinity norms) of each column."""
    k = X.shape[0]
    r = np.zeros(Y.shape)
    for j in range(k):
        r = r + X[:, j] * u[j]
    r = np.abs(r - Y)
    rows = np.abs(X[:, 0])
    for j in range(1, k):
        rows = rows + np.abs(X[:, j])
    worst_r, worst_x, worst_u, worst_y = r[0], rows[0], np.abs(u[0]), np.abs(Y[0])
    for i in range(1, k):
        worst_r = np.maximum(worst_r, r[i])
        worst_x = np.maximum(worst_x, rows[i])
        worst_u = np.maximum(worst_u, np.abs(u[i]))
        worst_y = np.maximum(worst_y, np.abs(Y[i]))
    scale = worst_x * worst_u + worst_y
    return np.where(scale > 0, worst_r / np.where(scale > 0, scale, 1.0), 0.0)


@dataclass
class BatchResult:
    """Outcome of :func:`simulate_batch`, one entry per trajectory (column).

    Attributes
    ----------
    times : ndarray, shape (k,)
        The output times.
    status, message, nfev, steps
        As :class:`BatchRun`, over the whole run.
    t, y : ndarray
        The last accepted time and state of each trajectory.
    reached : ndarray of int
        How many output times each trajectory reached.
    samples : ndarray, shape (n, m, k), or None
        Every sample, when kept (NaN where a trajectory did not get there).
    """

    times: np.ndarray
    status: np.ndarray
    message: list
    nfev: np.ndarray
    steps: np.ndarray
    t: np.ndarray
    y: np.ndarray
    reached: np.ndarray
    samples: np.ndarray | None = None

    @property
    def success(self) -> np.ndarray:
        return self.status == SUCCESS


def batch_options(model, *, t_end=None, method: str = "DOP853", rtol: float = 1e-10,
                  atol=1e-12, step: float | None = None, output_step=None, t_eval=None,
                  schedules=None, integrals=(), project: bool = True,
                  max_drift: float | None = None, max_cond: float = MAX_COND,
                  stability_every: int = 500) -> dict:
    """The options of :func:`simulate_batch` checked (a ValueError naming the
    argument) and normalised: ``times`` the output times, ``schedules`` as
    :meth:`formac.numeric.model.Model.schedules` gives them."""
    t_end = model.t_end if t_end is None else validate.number("t_end", t_end, positive=True)
    if method not in BATCH_METHODS:
        raise ValueError(f"`method` must be one of {', '.join(BATCH_METHODS)} for a batch; "
                         f"got {method!r}")
    if BATCH_METHODS[method] is None:
        step = validate.number("step", step, positive=True)
    elif step is not None:
        raise ValueError(f"`step` is only used by the fixed-step method RK4, not {method}")
    rows = tuple(validate.integer("integrals", r, minimum=0) for r in integrals)
    if any(r >= len(model.integrals) for r in rows):
        raise ValueError(f"`integrals`: the model has {len(model.integrals)} integrals")
    if not isinstance(project, bool):
        raise ValueError(f"`project` must be true or false, got {validate.shown(project)}")
    return {"t_end": t_end, "method": method, "step": step,
            "rtol": validate.number("rtol", rtol, positive=True),
            "atol": validate.atol_value(atol, len(model.coordinates) + len(model.speeds)
                                        + len(rows)),
            "times": validate.output_times(t_end, output_step, t_eval),
            "schedules": model.schedules(schedules), "integrals": rows, "project": project,
            "max_drift": None if max_drift is None else
            validate.number("max_drift", max_drift, positive=True),
            "max_cond": validate.number("max_cond", max_cond, positive=True),
            "stability_every": validate.integer("stability_every", stability_every, minimum=1)}


def simulate_batch(model, params, initial, *, t_end=None, method: str = "DOP853",
                   rtol: float = 1e-10, atol=1e-12, step: float | None = None,
                   output_step=None, t_eval=None, schedules=None, integrals=(),
                   project: bool = True, max_drift: float | None = None,
                   max_cond: float = MAX_COND, stability_every: int = 500, observe=None,
                   keep: bool = False, progress=None) -> BatchResult:
    """Simulate ``m`` trajectories of ``model`` from t = 0 to ``t_end`` at once.

    Parameters
    ----------
    params : sequence
        The parameter vector, one entry per parameter: a float (every
        trajectory's) or an array of shape (m,) (one value per trajectory).
    initial : array_like, shape (n, m)
        The initial states (coordinates, then speeds), one per column, as
        :meth:`formac.numeric.model.Model.state` makes them.
    t_end, method, rtol, atol, step, output_step, t_eval, schedules, project, max_drift,
    max_cond, stability_every
        As :func:`formac.numeric.simulate.simulate`; ``method`` one of
        :data:`BATCH_METHODS`.  (A fixed-step run restarts every
        ``stability_every`` steps where the one-at-a-time run checks the
        Jacobian's stability limit; the batch checks each step's ``h rho``.)
    integrals : sequence of int
        Positions of the integrals carried as states (after the speeds).
    observe : callable, optional
        ``observe(cols, k, t, y, p)``: the states ``y`` of the trajectories
        ``cols`` at the output times ``times[k]``, and the parameter list
        ``p`` there (entries floats or arrays over ``cols``).
    keep : bool
        Keep every sample (for small batches).
    progress : callable, optional
        ``progress(fraction)`` as the run goes on: the share of the batch's
        time integrated (each trajectory's time over ``t_end``, a stopped one
        counting in full), from 0 to 1; it only reads the run.

    Returns
    -------
    BatchResult
        Statuses and messages as ``simulate`` gives them, per trajectory.
    """
    from formac.numeric.simulate import segments, step_edges

    validate.callable_or_none("progress", progress)
    o = batch_options(model, t_end=t_end, method=method, rtol=rtol, atol=atol, step=step,
                      output_step=output_step, t_eval=t_eval, schedules=schedules,
                      integrals=integrals, project=project, max_drift=max_drift,
                      max_cond=max_cond, stability_every=stability_every)
    y0 = np.array(initial, dtype=float)
    nb = len(model.coordinates) + len(model.speeds)
    if y0.ndim != 2 or y0.shape[0] != nb:
        raise ValueError(f"`initial` must have shape ({nb}, m), a state per column; got "
                         f"{y0.shape}")
    m = y0.shape[1]
    p0 = []
    for k, v in enumerate(params):
        a = np.asarray(v, dtype=float)
        if a.shape not in ((), (m,)):
            raise ValueError(f"`params` entry {k + 1} must be a number or {m} numbers")
        p0.append(float(a) if a.ndim == 0 else a)
    if len(p0) != len(model.parameters):
        raise ValueError(f"`params` must have {len(model.parameters)} entries, got {len(p0)}")
    t_end, method, rtol, atol, step = o["t_end"], o["method"], o["rtol"], o["atol"], o["step"]
    project, max_drift, max_cond = o["project"], o["max_drift"], o["max_cond"]
    stability_every = o["stability_every"]
    fixed = BATCH_METHODS[method] is None
    times = o["times"]
    sched = o["schedules"]
    rows = o["integrals"]
    y = np.concatenate([y0, np.zeros((len(rows), m))])
    segs = segments(t_end, p0, sched)
    status = np.zeros(m, dtype=int)
    message = [DONE] * m
    nfev = np.zeros(m, dtype=int)
    steps = np.zeros(m, dtype=int)
    t_last = np.zeros(m)
    reached = np.zeros(m, dtype=int)
    samples = np.full((y.shape[0], m, times.size), np.nan) if keep else None
    sampled = set(np.unique(np.linspace(0, times.size - 1, min(times.size, 11))
                            .astype(int)).tolist())
    bad_cond: dict = {}  # column -> message of the first sampled time with a bad X
    guard = max_drift is not None and bool(model.conserved)
    conserved = [model.outputs.index(c) for c in model.conserved]

    def subset(p, cols):
        return [v if np.ndim(v) == 0 else v[cols] for v in p]

    for i, seg in enumerate(segs):
        ta, tb = seg.ta, seg.tb
        act = np.flatnonzero(status == SUCCESS)
        if not act.size:
            break
        p_start = subset(seg.params(ta), act)
        _, msgs = batch_conditions(model, np.full(act.size, ta), y[:nb, act], p_start, max_cond)
        for j, msg in msgs.items():
            status[act[j]] = SINGULAR
            message[act[j]] = f"{msg} at t = {ta:.6g}"
        act = np.flatnonzero(status == SUCCESS)
        if guard:
            c0 = np.full((len(conserved), m), np.nan)
            c0[:, act] = _conserved_values(model, ta, y[:, act], subset(seg.params(ta), act),
                                           conserved)
        system = ModelSystem(model, seg.constant(), m, rows, seg.functions())
        first_seg = i == 0
        lo = np.searchsorted(times, ta, side="left" if first_seg else "right")
        hi = np.searchsorted(times, tb, side="right")
        for ca, cb in pairwise(step_edges(fixed, ta, tb, step, stability_every)):
            act_mask = status == SUCCESS
            if not act_mask.any():
                break
            a = np.searchsorted(times, ca, side="left" if (first_seg and ca == ta) else "right")
            b = np.searchsorted(times, cb, side="right")
            a, b = max(a, lo), min(b, hi)
            local = times[a:b]

            def sink(cols, k, t, ys, a=a, seg=seg):
                kk = k + a
                reached[cols] = kk + 1
                if samples is not None:
                    samples[:, cols, kk] = ys
                p = _segment_params(seg, t, cols)
                hit = np.isin(kk, list(sampled))
                if hit.any():
                    hc = np.flatnonzero(hit)
                    cond, _ = batch_conditions(model, t[hc], ys[:nb, hc], subset(p, hc),
                                               max_cond)
                    for j, c in zip(hc.tolist(), cond.tolist(), strict=True):
                        col = int(cols[j])
                        if col not in bad_cond and not (math.isfinite(c) and c <= max_cond):
                            bad_cond[col] = (f"X became singular or ill-conditioned (condition "
                                             f"number {c:.3g}) by t = {t[j]:.6g}")
                if observe is not None:
                    observe(cols, kk, t, ys, p)

            def advance(run, act_mask=act_mask):
                t_now = np.where(act_mask & (run.status == SUCCESS), run.t, t_end)
                progress(float(np.mean(t_now)) / t_end)

            run = integrate_batch(system, (ca, cb), y, method, rtol=rtol, atol=atol,
                                  step=step if fixed else None, t_eval=local,
                                  quaternions=model.quaternions, project=project,
                                  check_stability=fixed, observe=sink, active=act_mask,
                                  advance=advance if progress is not None else None)
            ran = np.flatnonzero(act_mask)
            nfev[ran] += run.nfev[ran]
            steps[ran] += run.steps[ran]
            t_last[ran] = run.t[ran]
            y[:, ran] = run.y[:, ran]
            for c in ran.tolist():
                if run.status[c] != SUCCESS:
                    status[c] = run.status[c]
                    message[c] = run.message[c]
        if guard:
            act = np.flatnonzero(status == SUCCESS)
            now = _conserved_values(model, tb, y[:, act], subset(seg.params(tb), act), conserved)
            drift = np.max(relative_change(np.array(now), c0[:, act]), axis=0)
            for j in np.flatnonzero(drift > max_drift).tolist():
                status[act[j]] = INVARIANT_DRIFT
                message[act[j]] = (f"the conserved outputs drifted by {drift[j]:.3g} "
                                   f"(relative) > max_drift = {max_drift:.3g} by t = {tb:.6g}")
    for c, msg in bad_cond.items():
        if status[c] == SUCCESS:
            status[c] = SINGULAR
            message[c] = msg
    return BatchResult(times, status, message, nfev, steps, t_last, y, reached, samples)


def _conserved_values(model, t, y, p, positions) -> list:
    """The conserved outputs (by position) at the states ``y``."""
    with np.errstate(all="ignore"):
        outs = model.code.batch_outputs(np.full(y.shape[1], float(t)), y, p)
    return [np.broadcast_to(np.asarray(outs[k], dtype=float), (y.shape[1],)) for k in positions]


def _segment_params(seg, t, cols) -> list:
    """The parameter list of the segment ``seg`` for the trajectories ``cols`` at
    their times ``t`` (an array over ``cols``)."""
    p = [v if np.ndim(v) == 0 else v[cols] for v in seg.p]
    for pos, a, b in seg.dynamic:
        for k, ak, bk in zip(pos, a.tolist(), b.tolist(), strict=True):
            p[k] = ak + bk * t
    return p

"""The one driver: every integration of the numeric layer runs through :func:`integrate`.

:func:`integrate` builds the solver of a method of
:data:`formac.numeric.integrators.METHODS` and runs it step by step.  Between
accepted steps it

* projects the quaternion blocks back to unit norm (``project``): SciPy's
  solvers get their state replaced and their cached derivative (or, for BDF,
  the difference array) refreshed, so the next step starts from the
  projected state; the fixed-step solvers project themselves, before the
  derivative at the step's end is computed.  LSODA keeps its history in
  compiled code, where the state cannot be changed between steps: its
  output is normalised instead; ``LieRK4`` needs no projection;
* samples ``t_eval`` from the step's dense output (built before the
  projection; the samples are projected too);
* reports progress (``progress(t)``).

A stage of an explicit Runge-Kutta step that meets a singular X (the solve
raises) shortens the step and tries again, down to a step of 1e-10 t: the
run then stops where X becomes singular, not a whole step beyond.

It never raises because an integration failed: failures become the status of
the returned :class:`Run` (:mod:`formac.numeric.status`), and the output ends
at the last accepted step, without a non-finite number.  Bad arguments raise
ValueError naming them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import BDF
from scipy.integrate._ivp.rk import RungeKutta

from formac.numeric import validate
from formac.numeric.integrators import METHODS, method_and_step
from formac.numeric.quaternion import Blocks
from formac.numeric.status import (
    DONE,
    NON_FINITE,
    SINGULAR,
    SOLVER_FAILED,
    SUCCESS,
    NonFinite,
    Stop,
)

__all__ = ["Run", "integrate"]


@dataclass
class Run:
    """Outcome of :func:`integrate`.

    Attributes
    ----------
    t : ndarray, shape (m,)
        ``t_eval`` (as far as the integration got), or else the initial time
        and every accepted step.
    y : ndarray, shape (n, m)
        The states at ``t`` (one column per time, as in ``solve_ivp``).
    status, message : int, str
        See :data:`formac.numeric.status.STATUS`.
    nfev : int
        Right-hand sides evaluated (as the solver counts them).
    t_last, y_last : float, ndarray
        The last accepted step (the state a following integration starts from).
    """

    t: np.ndarray
    y: np.ndarray
    status: int
    message: str
    nfev: int
    t_last: float
    y_last: np.ndarray

    @property
    def success(self) -> bool:
        return self.status == SUCCESS


def _overflow(t) -> str:
    return f"The right-hand side overflowed (OverflowError) at t = {float(t):.6g}."


def _guarded(fun):
    """``fun`` with its failures as :class:`Stop`: an OverflowError (Python float
    arithmetic where numpy's would give inf) and a non-finite derivative.
    (Returning NaN to an adaptive solver would make it shrink the step forever.)
    A function that does this itself (a model's, with the attribute
    ``finite_checked``) is used as it is."""
    if getattr(fun, "finite_checked", False):
        return fun

    def g(t, y):
        try:
            v = fun(t, y)
        except (OverflowError, FloatingPointError):
            raise NonFinite(t, message=_overflow(t)) from None
        if not np.all(np.isfinite(v)):
            raise NonFinite(t, "The derivative")
        return v

    return g


class _Recorder:
    """Every step's end point, or the samples at ``t_eval``."""

    def __init__(self, t0, y0, t_eval, blocks) -> None:
        self.t_eval = t_eval
        self.blocks = blocks
        self.ts, self.ys = [], []
        if t_eval is None:
            self.ts.append(np.array([t0]))
            self.ys.append(y0[:, None].copy())
            self.next = 0
        else:
            self.next = int(np.searchsorted(t_eval, t0, side="right"))
            self.ts.append(t_eval[: self.next])
            self.ys.append(np.repeat(y0[:, None], self.next, axis=1))

    def wants(self, t) -> bool:
        """Whether the step ending at ``t`` covers a ``t_eval`` sample."""
        return self.t_eval is not None and np.searchsorted(self.t_eval, t, "right") > self.next

    def add(self, t, y, dense) -> None:
        if self.t_eval is None:
            self.ts.append(np.array([t]))
            self.ys.append((self.blocks.normalize(y) if self.blocks else y)[:, None].copy())
            return
        stop = int(np.searchsorted(self.t_eval, t, side="right"))
        times = self.t_eval[self.next : stop]
        self.next = stop
        if times.size == 0:
            return
        values = np.asarray(dense(times), dtype=float).reshape(y.size, times.size)
        if self.blocks:
            values = self.blocks.normalize(values, copy=False)
        self.ts.append(times)
        self.ys.append(values)

    def run(self, status, message, nfev, t_last, y_last) -> Run:
        return Run(np.concatenate(self.ts), np.concatenate(self.ys, axis=1), status, message,
                   int(nfev), float(t_last), np.array(y_last, dtype=float))


def _project(solver, blocks: Blocks) -> None:
    """Replace a SciPy solver's state by its projection and resync its caches."""
    y = blocks.normalize(solver.y)
    solver.y = y
    if isinstance(solver, BDF):
        solver.D[0] = y  # BDF predicts from its difference array, whose row 0 is y_n
    if hasattr(solver, "f"):
        solver.f = solver.fun(solver.t, y)  # explicit RK methods and Radau reuse f(t_n, y_n)


def integrate(fun, t_span, y0, method: str = "DOP853", *, rtol: float = 1e-10,
              atol=1e-12, step: float | None = None, t_eval=None, quaternions=(),
              project: bool = True, progress=None, check_stability: bool = False,
              options: dict | None = None) -> Run:
    """Integrate ``y' = fun(t, y)`` over ``t_span`` with ``method``.

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> array_like, shape (n,)``.
    t_span : 2-sequence of float
        ``(t0, t1)``, ``t0 < t1``.
    y0 : array_like, shape (n,)
        The initial state (finite).
    method : str
        A key of :data:`~formac.numeric.integrators.METHODS`.
    rtol, atol : float
        Tolerances of the adaptive methods (validated, unused by the
        fixed-step ones).
    step : float
        The step of the fixed-step methods (required by them, refused by the others).
    t_eval : array_like, optional
        Strictly increasing times within ``t_span`` to report.
    quaternions : sequence of 4-sequences of int
        The state's unit-quaternion blocks (positions of ``e1..e4``).
    project : bool
        Project the blocks between accepted steps (see the module docstring).
    progress : callable, optional
        ``progress(t)`` after every accepted step.
    check_stability : bool
        For ``RK4`` and ``LieRK4``: stop with status -4 before a step beyond
        the stability boundary (:func:`formac.numeric.stability.beyond_boundary`).
    options : dict, optional
        More keyword arguments for the solver (``first_step``, ``max_step``,
        ``newton_tol`` ...).

    Returns
    -------
    Run
    """
    if not callable(fun):
        raise ValueError(f"`fun` must be callable, got {fun!r}")
    m, step = method_and_step(method, step)
    t0, t1 = validate.span(t_span)
    try:
        y0 = np.array(y0, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("`y0` must be a 1-D array of real numbers") from None
    if y0.ndim != 1 or y0.size == 0 or not np.all(np.isfinite(y0)):
        raise ValueError("`y0` must be a non-empty 1-D array of finite numbers")
    validate.number("rtol", rtol, positive=True)
    atol = validate.atol_value(atol, y0.size)
    if t_eval is not None:
        t_eval = validate.sample_times("t_eval", t_eval, t0, t1)
    blocks = Blocks(quaternions, y0.size)
    if m.quaternions and not blocks:
        raise ValueError(f"`quaternions`: method {method!r} needs the state's quaternion blocks")
    if not isinstance(project, bool):
        raise ValueError(f"`project` must be true or false, got {validate.shown(project)}")
    validate.callable_or_none("progress", progress)
    if check_stability and not m.rk4_stability:
        raise ValueError(f"`check_stability` is only used by "
                         f"{', '.join(k for k, v in METHODS.items() if v.rk4_stability)}")
    kwargs = dict(options or {})
    if m.fixed_step:
        kwargs.update(step=step, quaternions=blocks.blocks, project=project)
        if m.rk4_stability:
            kwargs["check_stability"] = check_stability
    else:
        kwargs.update(rtol=rtol, atol=atol)
    between = project and m.projected and not m.fixed_step and bool(blocks)
    samples = blocks if (blocks and (project or m.quaternions)) else Blocks()
    try:
        solver = m.solver(_guarded(fun), t0, y0, t1, **kwargs)
    except Stop as e:  # at the initial state already
        return _Recorder(t0, y0, t_eval, Blocks()).run(e.status, e.message, 1, t0, y0)
    record = _Recorder(t0, solver.y, t_eval, samples)
    locate = isinstance(solver, RungeKutta)
    while True:
        t_prev, y_prev = solver.t, solver.y
        try:
            message = solver.step()
        except Stop as e:
            if e.status == SINGULAR and locate and solver.h_abs > 1e-10 * max(1.0, abs(t_prev)):
                solver.h_abs *= 0.25  # a stage met a singular X: shorten the step to find it
                continue
            return record.run(e.status, e.message, solver.nfev, t_prev, y_prev)
        if solver.status == "failed":
            return record.run(SOLVER_FAILED, message or "The solver failed.", solver.nfev,
                              t_prev, y_prev)
        if not np.all(np.isfinite(solver.y)):
            return record.run(NON_FINITE, f"The state became non-finite at t = "
                              f"{solver.t:.6g}.", solver.nfev, t_prev, y_prev)
        dense = solver.dense_output() if record.wants(solver.t) else None  # before projecting
        if between:
            _project(solver, blocks)
        record.add(solver.t, solver.y, dense)
        if progress is not None:
            progress(solver.t)
        if solver.status == "finished":
            y_last = samples.normalize(solver.y) if samples else solver.y
            return record.run(SUCCESS, DONE, solver.nfev, solver.t, y_last)

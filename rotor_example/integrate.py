"""Initial-value integration for the rotor simulation.

:func:`integrate` wraps :func:`scipy.integrate.solve_ivp` (methods ``"RK45"``,
``"DOP853"``, ``"LSODA"``, ``"Radau"``, ``"BDF"``, ``"RK23"``) and adds a
classical fixed-step fourth-order Runge-Kutta method ``"RK4"``, the kind of
integrator the 1977 paper's FORTRAN decks would have been run with, and the
structure-preserving fixed-step ``"LieRK4"`` of :mod:`rotor_example.geometric`
(a commutator-free Lie-group RK4 that keeps the Euler parameters on the unit
sphere without projection; it needs ``step`` and the ``quaternion`` index,
and is listed in :data:`GEOMETRIC_METHODS`, not in :data:`METHODS`, because it
only applies to states that carry a quaternion).

It never raises because an integration failed: the returned
:class:`IntegrationResult` carries a negative ``status`` and a ``message``
instead (bad *arguments* still raise ``ValueError``, whose message names the
argument in backticks, as SciPy does).

Two hooks act between accepted steps:

* ``renormalize(y) -> y`` projects the state back onto a constraint (for the
  rotor: the unit norm of the Euler parameters).  For the SciPy methods the
  solver object is then driven step by step: after each accepted step its
  state is replaced by the projected one (and its cached derivative, or for
  BDF the difference array, is refreshed to match).  Values reported at
  ``t_eval`` come from the solver's dense output and are projected too.
* ``progress(t)`` is called after every accepted step.
"""

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, Radau, solve_ivp

SCIPY_METHODS = {
    "RK45": RK45,
    "DOP853": DOP853,
    "LSODA": LSODA,
    "Radau": Radau,
    "BDF": BDF,
    "RK23": RK23,
}
METHODS = (*SCIPY_METHODS, "RK4")
#: Methods that need a quaternion block in the state (see rotor_example.geometric).
GEOMETRIC_METHODS = ("LieRK4",)
FIXED_STEP_METHODS = ("RK4", "LieRK4")

SUCCESS = 0
SOLVER_FAILED = -1
NON_FINITE = -2
UNSTABLE_STEP = -4  # (-3 is the rotor model's singular X)
#: RK4's stability boundary on the imaginary axis, 2 sqrt(2): |R(i y)| > 1 beyond it.
RK4_BOUNDARY = 2.0 * 2.0**0.5

_DONE = "The solver successfully reached the end of the integration interval."


@dataclass
class IntegrationResult:
    """Outcome of :func:`integrate`.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Output times: ``t_eval`` (as far as the integration got), or else the
        initial time and every accepted step.
    y : ndarray, shape (n, m)
        States at ``t`` (one column per time, as in ``solve_ivp``).
    status : int
        ``0`` success, ``-1`` the solver failed (e.g. step size too small),
        ``-2`` the state or its derivative became non-finite, ``-4`` a
        fixed step beyond the stability limit (``check_stability``).
    message : str
        Human-readable description of the outcome.
    nfev : int
        Number of right-hand-side evaluations.
    """

    t: np.ndarray
    y: np.ndarray
    status: int
    message: str
    nfev: int

    @property
    def success(self):
        """bool: whether the end of the interval was reached."""
        return self.status >= 0


def integrate(
    rhs,
    t_span,
    y0,
    method,
    rtol,
    atol,
    t_eval=None,
    renormalize=None,
    progress=None,
    *,
    step=None,
    quaternion=None,
    check_stability=False,
):
    """Integrate ``y' = rhs(t, y)`` from ``t_span[0]`` to ``t_span[1]``.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y) -> array_like, shape (n,)``.
    t_span : 2-sequence of float
        ``(t0, t1)`` with ``t0 < t1``.
    y0 : array_like, shape (n,)
        Initial state (finite).
    method : str
        One of ``"RK45"``, ``"DOP853"``, ``"LSODA"``, ``"Radau"``, ``"BDF"``,
        ``"RK23"`` (adaptive, SciPy), ``"RK4"`` (fixed step ``step``) or
        ``"LieRK4"`` (fixed step ``step``, quaternion block at ``quaternion``).
    rtol, atol : float
        Relative (``> 0``) and absolute (``>= 0``, scalar or shape ``(n,)``)
        tolerances of the adaptive methods; validated but unused by ``"RK4"``.
    t_eval : array_like, shape (m,), optional
        Strictly increasing times within ``t_span`` at which to report the
        solution.  For ``"RK4"`` values between grid points come from cubic
        Hermite interpolation.
    renormalize : callable, optional
        ``renormalize(y) -> y`` applied to the state after every accepted
        step and to every reported ``t_eval`` sample.  Not supported by
        ``"LSODA"``, whose history lives inside its compiled solver.
    progress : callable, optional
        ``progress(t)`` called after every accepted step.
    step : float, keyword-only
        Step size, required by (and only allowed with) ``"RK4"`` and
        ``"LieRK4"``.  The last step is shortened to end exactly at
        ``t_span[1]``.
    quaternion : int, keyword-only
        For ``"LieRK4"`` (required, and only allowed there): the index of
        ``e1`` of the Euler parameters ``e1, e2, e3, e4`` in the state, whose
        rates must be ``1/2 eps (x) (w, 0)`` (the paper's Eqs. 27-30).
        ``renormalize`` is not needed, nor allowed, with this method.
    check_stability : bool, keyword-only
        For ``"RK4"`` and ``"LieRK4"``: estimate at every step the fastest
        local rate ``rho`` from the two stages at ``t + h/2`` (the stiffness
        detection of Hairer & Wanner, *Solving ODEs II*, IV.2:
        ``h rho ~ 2 |k3 - k2| / |k2 - k1|``) and stop with status ``-4``
        before the step is taken once ``h rho`` exceeds RK4's stability
        boundary ``2 sqrt(2)``.  ``|J v| / |v|`` can exceed the spectral
        radius of a non-normal Jacobian, so the check is conservative: it
        may stop somewhat below the linear stability limit (where RK4
        already damps the fastest mode by several percent per step).

    Returns
    -------
    IntegrationResult
        Never raised for a failed integration: see ``status`` and ``message``.

    Raises
    ------
    ValueError
        If an argument is invalid; the message names it in backticks.
    """
    if check_stability and method not in FIXED_STEP_METHODS:
        raise ValueError(f"`check_stability` is only used by {', '.join(FIXED_STEP_METHODS)}")
    if method in GEOMETRIC_METHODS or quaternion is not None:
        return _geometric(rhs, t_span, y0, method, rtol, atol, t_eval, renormalize, progress,
                          step, quaternion, check_stability)
    t0, t1, y0, atol, t_eval = _validate(
        rhs, t_span, y0, method, rtol, atol, t_eval, renormalize, progress, step
    )
    if method == "RK4":
        return _rk4(rhs, t0, t1, y0, step, t_eval, renormalize, progress, check_stability)
    f = _AdaptiveRHS(rhs)
    if renormalize is None and progress is None:
        try:
            sol = solve_ivp(f, (t0, t1), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
        except _RHSOverflow:
            pass  # run again step by step below: that keeps the states before the overflow
        else:
            return IntegrationResult(sol.t, sol.y, int(sol.status), sol.message, int(sol.nfev))
    try:
        solver = SCIPY_METHODS[method](f, t0, y0, t1, rtol=rtol, atol=atol)
    except _RHSOverflow as e:  # at the initial state already
        return _Recorder(t0, y0, t_eval, renormalize).result(NON_FINITE, _overflow(e.t), 1)
    return _drive(solver, y0, t_eval, renormalize, progress)


class _RHSOverflow(Exception):
    def __init__(self, t: float) -> None:
        super().__init__(t)
        self.t = t


class _AdaptiveRHS:
    """``rhs`` for SciPy's adaptive solvers: an ``OverflowError`` (Python float
    arithmetic overflowing inside ``rhs``, where numpy's would give inf) ends
    the run with status -2 and a message, not a traceback.  (Returning NaN
    instead would make the solvers shrink the step forever.)"""

    def __init__(self, rhs) -> None:
        self.rhs = rhs

    def __call__(self, t, y):
        try:
            return self.rhs(t, y)
        except OverflowError:
            raise _RHSOverflow(float(t)) from None


def _overflow(t) -> str:
    return f"The right-hand side overflowed (OverflowError) at t = {t:.6g}."


def _geometric(rhs, t_span, y0, method, rtol, atol, t_eval, renormalize, progress, step,
               quaternion, check_stability):
    """Dispatch ``"LieRK4"`` to :mod:`rotor_example.geometric`."""
    if method not in GEOMETRIC_METHODS:
        _validate(rhs, t_span, y0, method, rtol, atol, t_eval, renormalize, progress, step)
        raise ValueError(f"`quaternion` is only used by {', '.join(GEOMETRIC_METHODS)}")
    if quaternion is None:
        raise ValueError(f"`quaternion` (the index of e1 in the state) is required by {method!r}")
    if renormalize is not None:
        raise ValueError(f"`renormalize` is not needed by {method!r}, which keeps the "
                         "quaternion at unit norm")
    if step is None or not (np.isscalar(step) and np.isfinite(step) and step > 0):
        raise ValueError(f"`step` must be a positive finite number for method {method!r}")
    # rtol and atol are validated (for a uniform interface) but unused
    _validate(rhs, t_span, y0, "RK4", rtol, atol, t_eval, None, progress, step)
    from rotor_example.geometric import lie_rk4

    return lie_rk4(rhs, t_span, y0, step, quaternion, t_eval=t_eval, progress=progress,
                   check_stability=check_stability)


def _validate(rhs, t_span, y0, method, rtol, atol, t_eval, renormalize, progress, step):
    """Check the arguments of :func:`integrate`; return them normalized."""
    if not callable(rhs):
        raise ValueError("`rhs` must be callable")
    if method not in METHODS:
        raise ValueError(f"`method` must be one of {', '.join(METHODS + GEOMETRIC_METHODS)}; "
                         f"got {method!r}")
    try:
        t0, t1 = (float(t) for t in t_span)
    except (TypeError, ValueError):
        raise ValueError("`t_span` must be a pair of numbers (t0, t1)") from None
    if not (np.isfinite(t0) and np.isfinite(t1) and t0 < t1):
        raise ValueError("`t_span` must be finite with t_span[0] < t_span[1]")
    try:
        y0 = np.array(y0, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("`y0` must be a 1-D array of real numbers") from None
    if y0.ndim != 1 or y0.size == 0 or not np.all(np.isfinite(y0)):
        raise ValueError("`y0` must be a non-empty 1-D array of finite numbers")
    if not (np.isscalar(rtol) and np.isreal(rtol) and np.isfinite(rtol) and rtol > 0):
        raise ValueError("`rtol` must be positive")
    atol = np.asarray(atol, dtype=float)
    if atol.shape not in ((), y0.shape) or not np.all(np.isfinite(atol)) or np.any(atol < 0):
        raise ValueError("`atol` must be non-negative and either a scalar or of shape (n,)")
    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float)
        if t_eval.ndim != 1 or not np.all(np.isfinite(t_eval)):
            raise ValueError("`t_eval` must be a 1-D array of finite times")
        if np.any(np.diff(t_eval) <= 0):
            raise ValueError("`t_eval` must be strictly increasing")
        if t_eval.size and (t_eval[0] < t0 or t_eval[-1] > t1):
            raise ValueError("`t_eval` must lie within `t_span`")
    if renormalize is not None and not callable(renormalize):
        raise ValueError("`renormalize` must be callable or None")
    if renormalize is not None and method == "LSODA":
        raise ValueError("`renormalize` is not supported by method 'LSODA'")
    if progress is not None and not callable(progress):
        raise ValueError("`progress` must be callable or None")
    if method == "RK4":
        if step is None or not (np.isscalar(step) and np.isfinite(step) and step > 0):
            raise ValueError("`step` must be a positive finite number for method 'RK4'")
    elif step is not None:
        raise ValueError("`step` is only used by method 'RK4'")
    return t0, t1, y0, (float(atol) if atol.ndim == 0 else atol), t_eval


class _Recorder:
    """Collect output: every step's end point, or samples at ``t_eval``."""

    def __init__(self, t0, y0, t_eval, renormalize):
        self.t_eval = t_eval
        self.renormalize = renormalize
        self.ts, self.ys = [], []
        if t_eval is None:
            self.ts.append(np.array([t0]))
            self.ys.append(y0[:, None].copy())
            self.next = 0
        else:
            self.next = int(np.searchsorted(t_eval, t0, side="right"))
            self.ts.append(t_eval[: self.next])
            self.ys.append(np.repeat(y0[:, None], self.next, axis=1))

    def wants(self, t):
        """Whether the step ending at ``t`` covers a ``t_eval`` sample."""
        return self.t_eval is not None and np.searchsorted(self.t_eval, t, "right") > self.next

    def add(self, t, y, dense):
        """Record the step ending at ``(t, y)``; ``dense(times)`` interpolates it."""
        if self.t_eval is None:
            self.ts.append(np.array([t]))
            self.ys.append(y[:, None].copy())
            return
        stop = int(np.searchsorted(self.t_eval, t, side="right"))
        times = self.t_eval[self.next : stop]
        self.next = stop
        if times.size == 0:
            return
        values = np.asarray(dense(times), dtype=float).reshape(y.size, times.size)
        if self.renormalize is not None:
            values = np.column_stack([self.renormalize(v) for v in values.T])
        self.ts.append(times)
        self.ys.append(values)

    def result(self, status, message, nfev):
        return IntegrationResult(
            np.concatenate(self.ts), np.concatenate(self.ys, axis=1), status, message, int(nfev)
        )


def _project(solver, renormalize):
    """Replace the solver's state by ``renormalize(state)`` and resync its caches."""
    y = np.asarray(renormalize(solver.y.copy()), dtype=float)
    if y.shape != solver.y.shape:
        raise ValueError("`renormalize` must return an array of the state's shape")
    solver.y = y
    if isinstance(solver, BDF):
        solver.D[0] = y  # BDF predicts from its difference array, whose row 0 is y_n
    if hasattr(solver, "f"):
        solver.f = solver.fun(solver.t, y)  # explicit RK methods and Radau reuse f(t_n, y_n)


def _drive(solver, y0, t_eval, renormalize, progress):
    """Run a SciPy ``OdeSolver`` step by step, applying the hooks between steps."""
    record = _Recorder(solver.t, y0, t_eval, renormalize)
    while True:
        try:
            message = solver.step()
        except _RHSOverflow as e:
            return record.result(NON_FINITE, _overflow(e.t), solver.nfev)
        if solver.status == "failed":
            return record.result(SOLVER_FAILED, message, solver.nfev)
        if not np.all(np.isfinite(solver.y)):
            return record.result(NON_FINITE, _non_finite(solver.t), solver.nfev)
        # Dense output must be built before the state is modified.
        dense = solver.dense_output() if record.wants(solver.t) else None
        if renormalize is not None:
            _project(solver, renormalize)
        record.add(solver.t, solver.y, dense)
        if progress is not None:
            progress(solver.t)
        if solver.status == "finished":
            return record.result(SUCCESS, _DONE, solver.nfev)


def _beyond_boundary(h, k1, k2, k3):
    """Whether ``h rho``, ``rho ~ |k3 - k2| / |Y3 - Y2|`` from the two stages at
    ``t + h/2`` (``Y3 - Y2 = h/2 (k2 - k1)``), exceeds :data:`RK4_BOUNDARY`."""
    den = float(np.linalg.norm(k2 - k1))
    num = float(np.linalg.norm(k3 - k2))
    if not (den > 1e-8 * float(np.linalg.norm(k1))):  # no curvature to measure (or NaN)
        return not math.isfinite(num)
    return 2.0 * num > RK4_BOUNDARY * den


def _unstable(h, t):
    return (f"Step {h:.3g} is beyond the stability limit of the fixed-step method at "
            f"t = {t:.6g}: the fastest local rate times the step exceeds 2 sqrt(2).")


def _non_finite(t):
    return f"The state or its derivative became non-finite at t = {t:.6g} (unstable step size?)."


def fixed_grid(t0: float, t1: float, step: float) -> np.ndarray:
    """The times of a fixed-step run from t0 to t1: steps of ``step``, the
    last one shortened to end exactly at t1."""
    n_steps = max(1, int(np.ceil((t1 - t0) / step - 1e-9)))
    grid = t0 + step * np.arange(n_steps + 1)
    grid[-1] = t1
    return grid


class GuardedRHS:
    """``rhs`` for a fixed-step method: counts calls (``nfev``) and turns a
    blow-up into NaNs (a non-finite state is not passed on; an
    ``OverflowError`` of Python float arithmetic inside ``rhs`` gives NaN), so
    the caller reports status -2 instead of raising."""

    def __init__(self, rhs) -> None:
        self.rhs = rhs
        self.nfev = 0

    def __call__(self, t, y):
        self.nfev += 1
        if not math.isfinite(y.sum()):  # a stage of a blown-up step: do not call rhs
            return np.full(y.shape, np.nan)
        try:
            return np.asarray(self.rhs(t, y), dtype=float).reshape(y.shape)
        except (OverflowError, FloatingPointError):
            return np.full(y.shape, np.nan)


def _rk4(rhs, t0, t1, y0, step, t_eval, renormalize, progress, check_stability=False):
    """Classical fixed-step Runge-Kutta integration with blow-up detection.

    An ``OverflowError`` raised by ``rhs`` (Python float arithmetic overflows
    where numpy's returns inf) counts as a non-finite derivative: the result
    is status ``-2``, not an exception.
    """
    grid = fixed_grid(t0, t1, step)
    f = GuardedRHS(rhs)

    record = _Recorder(t0, y0, t_eval, renormalize)
    y = y0.copy()
    with np.errstate(over="ignore", invalid="ignore"):
        f_old = f(t0, y)
        for t_old, t_new in pairwise(grid):
            h = t_new - t_old
            k2 = f(t_old + h / 2, y + h / 2 * f_old)
            k3 = f(t_old + h / 2, y + h / 2 * k2)
            if check_stability and _beyond_boundary(h, f_old, k2, k3):
                return record.result(UNSTABLE_STEP, _unstable(h, t_old), f.nfev)
            k4 = f(t_new, y + h * k3)
            y_new = y + h / 6 * (f_old + 2 * k2 + 2 * k3 + k4)
            if not np.all(np.isfinite(y_new)):
                return record.result(NON_FINITE, _non_finite(t_new), f.nfev)
            if renormalize is not None:
                y_new = np.asarray(renormalize(y_new), dtype=float)
            f_new = f(t_new, y_new)
            if not (np.all(np.isfinite(y_new)) and np.all(np.isfinite(f_new))):
                return record.result(NON_FINITE, _non_finite(t_new), f.nfev)
            dense = _hermite(t_old, t_new, y, y_new, f_old, f_new)
            record.add(t_new, y_new, dense)
            if progress is not None:
                progress(t_new)
            y, f_old = y_new, f_new
    return record.result(SUCCESS, _DONE, f.nfev)


def _hermite(t_old, t_new, y_old, y_new, f_old, f_new):
    """Return the cubic Hermite interpolant of one step, ``times -> (n, m)``."""

    def dense(times):
        h = t_new - t_old
        s = (np.asarray(times) - t_old) / h
        h00 = (1 + 2 * s) * (1 - s) ** 2
        h10 = s * (1 - s) ** 2
        h01 = s**2 * (3 - 2 * s)
        h11 = s**2 * (s - 1)
        return (
            np.outer(y_old, h00)
            + np.outer(h * f_old, h10)
            + np.outer(y_new, h01)
            + np.outer(h * f_new, h11)
        )

    return dense

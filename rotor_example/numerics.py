"""Numerical safeguards for the rotor simulation (issue 6).

Built on the model's public API (``rhs_function``, ``initial_state``,
``invariants``, ``xy``) and :func:`rotor_example.integrate.integrate`, this
module adds what the hard cases of ``tests/numerics`` need:

* :func:`solve_udot`: the solve of ``X u' = Y`` with its condition number and
  relative residual, or a named status (``X`` singular, not negative
  definite, or too ill-conditioned) instead of NaNs;
* :func:`stability_limit` / :func:`rk4_growth`: where a fixed-step method
  (``"RK4"``, ``"LieRK4"``, which share the RK4 stability polynomial
  ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``) becomes unstable, from the
  eigenvalues of a finite-difference Jacobian;
* :func:`simulate`: a run with every argument checked before the first
  step, loads that switch at given times (the run is split there: one
  integration per segment, the end state of one the start of the next), a
  stability guard for the fixed-step methods (status :data:`UNSTABLE_STEP`
  instead of garbage numbers) and an optional drift guard on ``K`` and ``H``
  for load-free segments (status :data:`INVARIANT_DRIFT`).

The stability guard has two parts.  Before each segment, and every
``stability_every`` steps, the eigenvalues of a central-difference Jacobian
(``2 n`` right-hand-side calls) give the linear limit (:func:`stability_limit`).
The fastest rates change along the motion (for a tumbling gyrostat the
nutation frequency moves by a factor 2 within a revolution), so in between
every step also estimates ``h rho`` from its own stages (``integrate``'s
``check_stability``, at the cost of two vector norms) and stops before a
step beyond RK4's boundary ``2 sqrt(2)``.  A stable step that is still too
long (RK4 damps a mode with ``h |lambda| = 1.4`` by 5 % per step) is not an
instability: with ``max_drift`` the conservation laws catch it.

Euler parameters.  With every method but ``"LSODA"`` and ``"LieRK4"`` the
quaternion is projected back to unit norm after every accepted step
(``integrate``'s ``renormalize`` hook; the solver's cached derivative is
refreshed, so the next step starts from the projected state).  The
dynamics of ``q`` and ``u`` do not depend on the quaternion, so the
projection changes no ``q, u`` trajectory; it removes the norm's drift, an
``O(tolerance)`` error, from the attitude and from ``x``.  ``"LieRK4"``
(:mod:`rotor_example.geometric`) needs no projection: it moves the
quaternion by exact rotations.  ``"LSODA"`` keeps its history in compiled
code, where the state cannot be changed between steps; its output
quaternion is normalized (which is what the projection would have given
for ``theta``, up to the drift's effect on ``x``).  ``theta`` comes from
``arccos`` of the clipped ``C11`` (:func:`rotor_example.kinematics.theta`),
so it lies in ``[0, pi]`` and is never NaN.

Statuses (``Run.status``): ``0`` success; ``-1`` the solver failed; ``-2``
the state became non-finite; ``-3`` ``X`` singular or ill-conditioned;
``-4`` a fixed step beyond the stability limit; ``-5`` ``K`` or ``H``
drifted beyond ``max_drift``.  :data:`STATUS_NAMES` names them.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from rotor_example import kinematics
from rotor_example.integrate import (
    FIXED_STEP_METHODS,
    GEOMETRIC_METHODS,
    METHODS,
    NON_FINITE,
    SOLVER_FAILED,
    SUCCESS,
    UNSTABLE_STEP,
    integrate,
)
from rotor_example.params import PAPER_PARAMS, validate_params

__all__ = [
    "INVARIANT_DRIFT",
    "MAX_COND",
    "MAX_RESIDUAL",
    "NON_FINITE",
    "SINGULAR",
    "SOLVER_FAILED",
    "STATUS_NAMES",
    "SUCCESS",
    "UNSTABLE_STEP",
    "Run",
    "Solve",
    "Stability",
    "jacobian",
    "normalize_quaternion",
    "rk4_growth",
    "simulate",
    "solve_udot",
    "stability_limit",
]

SINGULAR = -3
INVARIANT_DRIFT = -5
STATUS_NAMES = {
    SUCCESS: "success",
    SOLVER_FAILED: "solver failed",
    NON_FINITE: "non-finite state",
    SINGULAR: "X singular or ill-conditioned",
    UNSTABLE_STEP: "step beyond the stability limit",
    INVARIANT_DRIFT: "invariant drift",
}
#: Beyond this condition number the solve of X u' = Y loses too many digits
#: (the model's own limit, ``rotor_example.model.MAX_COND``).
MAX_COND = 1e13
#: A solve whose relative residual exceeds this is not trusted.
MAX_RESIDUAL = 1e-10
QUAT = 8  # index of e1 in the rotor state (q, u1..u7, e1..e4, x1..x3)
_ALL_METHODS = METHODS + GEOMETRIC_METHODS


# -- the linear solve ------------------------------------------------------------------------
@dataclass
class Solve:
    """Outcome of :func:`solve_udot`.

    Attributes
    ----------
    udot : ndarray, shape (n,)
        The solution (NaN-free; zeros when ``status`` is not 0).
    status : int
        ``0`` or :data:`SINGULAR`.
    message : str
        What happened.
    cond : float
        2-norm condition number of ``X`` (``inf`` if singular).
    residual : float
        ``|X udot - Y| / (|X| |udot| + |Y|)`` (infinity norms): the normwise
        relative backward error of the solve; ``nan`` when not solved.
    """

    udot: np.ndarray
    status: int
    message: str
    cond: float
    residual: float

    @property
    def success(self) -> bool:
        return self.status == SUCCESS


def solve_udot(X, Y, max_cond: float = MAX_COND, max_residual: float = MAX_RESIDUAL) -> Solve:
    """Solve ``X udot = Y`` (the paper's Eq. 26), or report why not.

    ``-X`` is the mass matrix: symmetric positive definite for a physical
    system.  It is factored by Cholesky; a failed factorization (a rotor of
    zero mass and inertia, say) or a condition number above ``max_cond`` is
    status :data:`SINGULAR` with a message, never NaNs.

    Parameters
    ----------
    X : array_like, shape (n, n)
    Y : array_like, shape (n,)
    max_cond : float
        Largest acceptable 2-norm condition number.
    max_residual : float
        Largest acceptable relative residual (see :class:`Solve`).

    Returns
    -------
    Solve
    """
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    n = Y.size
    zeros = np.zeros(n)
    if X.shape != (n, n):
        raise ValueError(f"`X` must have shape ({n}, {n}), got {X.shape}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Y))):
        return Solve(zeros, SINGULAR, "X or Y is not finite", math.inf, math.nan)
    try:
        factor = linalg.cho_factor(-X, lower=True, check_finite=False)
    except linalg.LinAlgError:
        return Solve(zeros, SINGULAR, "X is singular: -X is not positive definite (a rotor of "
                     "zero mass and inertia, or inertia that no body has)", math.inf, math.nan)
    cond = float(np.linalg.cond(X))
    if not math.isfinite(cond) or cond > max_cond:
        return Solve(zeros, SINGULAR, f"X is ill-conditioned: condition number {cond:.3g} > "
                     f"{max_cond:.3g}", cond, math.nan)
    udot = linalg.cho_solve(factor, -Y, check_finite=False)
    residual = _residual(X, udot, Y)
    if not residual <= max_residual:
        return Solve(zeros, SINGULAR, f"the solve of X udot = Y left a relative residual "
                     f"{residual:.3g} > {max_residual:.3g}", cond, residual)
    return Solve(udot, SUCCESS, "solved", cond, residual)


def _residual(X, udot, Y) -> float:
    scale = np.abs(X).sum(axis=1).max() * np.abs(udot).max() + np.abs(Y).max()
    r = np.abs(X @ udot - Y).max()
    return float(r / scale) if scale > 0 else 0.0


# -- stability of the fixed-step methods ------------------------------------------------------
def rk4_growth(z) -> np.ndarray:
    """``|R(z)|`` of the classical RK4 (and of ``"LieRK4"``), ``R(z) = sum z^k/k!, k <= 4``."""
    z = np.asarray(z, dtype=complex)
    return np.abs(1 + z * (1 + z / 2 * (1 + z / 3 * (1 + z / 4))))


def jacobian(rhs, t, y, rel_step: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian ``df/dy`` at ``(t, y)``, shape (n, n); ``2 n`` calls."""
    y = np.asarray(y, dtype=float)
    J = np.empty((y.size, y.size))
    for j in range(y.size):
        d = rel_step * max(1.0, abs(y[j]))
        yp, ym = y.copy(), y.copy()
        yp[j] += d
        ym[j] -= d
        J[:, j] = (np.asarray(rhs(t, yp)) - np.asarray(rhs(t, ym))) / (2 * d)
    return J


@dataclass
class Stability:
    """Outcome of :func:`stability_limit`.

    Attributes
    ----------
    limit : float
        Largest step for which no eigenvalue's mode is amplified by the
        method more than by the exact flow (``inf`` if none limits it).
    growth : float
        ``max |R(h lam)| / max(1, |exp(h lam)|)`` at the given step: above
        ``1`` the step amplifies a mode the true solution does not.
    eigenvalues : ndarray
        Eigenvalues of the Jacobian.
    nfev : int
        Right-hand-side calls spent.
    """

    limit: float
    growth: float
    eigenvalues: np.ndarray
    nfev: int

    def stable(self, step: float) -> bool:
        return step <= self.limit


_TOL = 1e-6  # amplification allowed beyond the exact flow's


def _excess(z) -> np.ndarray:
    z = np.asarray(z, dtype=complex)
    exact = np.exp(np.minimum(z.real, 700.0))
    return rk4_growth(z) / np.maximum(1.0, exact)


def stability_limit(rhs, t, y, step: float | None = None) -> Stability:
    """The RK4 stability limit of the linearization at ``(t, y)``.

    For each eigenvalue ``lam`` of the Jacobian the step is increased along
    the ray ``h lam`` until ``|R(h lam)|`` first exceeds ``max(1,
    |exp(h lam)|)`` (by more than 1e-6): a mode the exact flow keeps
    bounded (or grows more slowly) is then amplified by every step.  On the
    imaginary axis the limit is ``2 sqrt(2) / |lam|``.  A growing physical mode
    (``Re lam > 0``) does not by itself limit the step.

    Parameters
    ----------
    rhs : callable
        ``f(t, y)``.
    t : float
    y : array_like, shape (n,)
    step : float, optional
        A step whose growth factor to report.

    Returns
    -------
    Stability
    """
    J = jacobian(rhs, t, y)
    lam = np.linalg.eigvals(J)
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
    return Stability(limit, growth, np.linalg.eigvals(J), 2 * np.asarray(y).size)


# -- the run ----------------------------------------------------------------------------------
@dataclass
class Run:
    """A guarded simulation's trajectory and checks (one column per time).

    ``status`` and ``message`` as in the module docstring; ``segments`` the
    ``(t_start, t_end)`` integrated with each parameter set; ``stability``
    the :class:`Stability` checks of a fixed-step run; ``nfev`` the
    right-hand-side calls of the integration (``nfev_checks`` those of the
    stability checks); ``cond`` the condition number of ``X`` at up to 11
    sampled output times.
    """

    t: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    K: np.ndarray
    H: np.ndarray
    Hvec: np.ndarray
    status: int
    message: str
    nfev: int
    cond: np.ndarray
    method: str
    seconds: float
    segments: list = field(default_factory=list)
    stability: list = field(default_factory=list)
    nfev_checks: int = 0

    @property
    def success(self) -> bool:
        return self.status == SUCCESS

    @property
    def q(self):
        return self.y[0]

    @property
    def u(self):
        return self.y[1:8]

    @property
    def quat(self):
        return self.y[8:12]

    @property
    def x(self):
        return self.y[12:15]


def normalize_quaternion(y):
    """A copy of the rotor state ``y`` with the Euler parameters at unit norm."""
    y = np.array(y, dtype=float)
    y[QUAT : QUAT + 4] /= math.sqrt(float(np.sum(y[QUAT : QUAT + 4] ** 2)))
    return y


def _positive(name, v, allow_zero=False):
    ok = isinstance(v, int | float | np.floating | np.integer) and not isinstance(v, bool)
    if not ok or not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        what = "non-negative" if allow_zero else "positive"
        raise ValueError(f"`{name}` must be a {what} finite number, got {v!r}")
    return float(v)


def _check_switches(switches, params, t_end):
    """Validate ``switches`` and return ``[(t_start, t_stop, params), ...]``."""
    segments = []
    t_prev, p = 0.0, params
    for item in switches:
        try:
            t_switch, changes = item
        except (TypeError, ValueError):
            raise ValueError("`switches` must be a sequence of (time, {name: value}) pairs") \
                from None
        t_switch = _positive("switches", t_switch)
        if not t_prev < t_switch < t_end:
            raise ValueError(f"`switches`: times must increase within (0, t_end), got {t_switch}")
        if not isinstance(changes, dict):
            raise ValueError(f"`switches`: the changes at t = {t_switch} must be a dict")
        segments.append((t_prev, t_switch, p))
        p = validate_params({**p, **changes})
        t_prev = t_switch
    segments.append((t_prev, t_end, p))
    return segments


def _loads_free(p) -> bool:
    return not (any(p["F"]) or any(p["T"]))


def simulate(model, params=None, t_end: float = 100.0, *, q0: float = 0.0,
             u0=(0, 0, 0, 1, 0, 0, 0), quat0=(0, 0, 0, 1), x0=(0, 0, 0),
             method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12,
             step: float | None = None, t_eval=None, switches=(), stability_every: int = 500,
             max_drift: float | None = None, max_cond: float = MAX_COND) -> Run:
    """Simulate the rotor spacecraft with every argument checked first.

    Parameters
    ----------
    model : RotorModel
        From :func:`rotor_example.load_model`.
    params : dict, optional
        The paper's parameters by default.
    t_end : float
        End time (``> 0``); the run starts at 0.
    q0, u0, quat0, x0
        Initial hinge angle, speeds, Euler parameters (unit norm) and position.
    method : str
        A method of :data:`rotor_example.integrate.METHODS` or ``"LieRK4"``.
    rtol, atol : float
        Tolerances of the adaptive methods (``rtol > 0``, ``atol >= 0``).
    step : float, optional
        The step of ``"RK4"`` and ``"LieRK4"`` (required for them only).
    t_eval : array_like, optional
        Output times in ``[0, t_end]``; default every step.
    switches : sequence of (float, dict)
        Parameter changes at increasing times in ``(0, t_end)``, e.g.
        ``[(5.0, {"T": (0, 0, 1)})]``: the run is split there.
    stability_every : int
        For the fixed-step methods, the stability limit is checked at the
        start of every segment and again every ``stability_every`` steps.
    max_drift : float, optional
        Stop with :data:`INVARIANT_DRIFT` when ``K`` or ``|H|`` of a
        load-free segment drifts by more than this (relative), checked at
        the stability checkpoints (fixed step) or at the end of each segment.
    max_cond : float
        Largest condition number of ``X`` accepted (checked at the start of
        every segment and at sampled output times).

    Returns
    -------
    Run
        Failures (singular X, blow-up, unstable step, drift) are a negative
        ``status`` with a ``message``; the output then ends where the run
        stopped and holds no non-finite number.

    Raises
    ------
    ValueError
        For any invalid argument, naming it, before the first step: NaN or
        inf in ``params`` or the initial state, negative masses, inertia no
        rigid body has, ``t_end <= 0``, ``rtol <= 0``, an unknown method, a
        missing or non-positive step.
    """
    p = validate_params(PAPER_PARAMS if params is None else params)
    t_end = _positive("t_end", t_end)
    if method not in _ALL_METHODS:
        raise ValueError(f"`method` must be one of {', '.join(_ALL_METHODS)}, got {method!r}")
    _positive("rtol", rtol)
    atol_arr = np.asarray(atol, dtype=float)
    if atol_arr.shape not in ((), (15,)) or not np.all(np.isfinite(atol_arr)) or \
            np.any(atol_arr < 0):
        raise ValueError(f"`atol` must be non-negative finite (scalar or 15 values), got {atol!r}")
    fixed = method in FIXED_STEP_METHODS
    if fixed:
        if step is None:
            raise ValueError(f"`step` is required by method {method!r}")
        step = _positive("step", step)
    elif step is not None:
        raise ValueError(f"`step` is only used by {', '.join(FIXED_STEP_METHODS)}")
    if max_drift is not None:
        max_drift = _positive("max_drift", max_drift)
    if isinstance(stability_every, bool) or not isinstance(stability_every, int) or \
            stability_every < 1:
        raise ValueError(f"`stability_every` must be a positive integer, got {stability_every!r}")
    y0 = model.initial_state(q0, u0, quat0, x0)
    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float)
        if t_eval.ndim != 1 or not np.all(np.isfinite(t_eval)) or np.any(np.diff(t_eval) <= 0):
            raise ValueError("`t_eval` must be a strictly increasing 1-D array of finite times")
        if t_eval.size and (t_eval[0] < 0 or t_eval[-1] > t_end):
            raise ValueError("`t_eval` must lie within [0, t_end]")
    segments = _check_switches(switches, p, t_end)

    start = time.perf_counter()
    singular = _singular_types()
    ts, ys, nfev, nfev_checks = [], [], 0, 0
    checks, done = [], []
    status, message = SUCCESS, ""
    y = y0
    for i, (ta, tb, ps) in enumerate(segments):
        solve = solve_udot(*model.xy(y[0], y[1:8], ps), max_cond=max_cond)
        if not solve.success:
            status, message = SINGULAR, f"{solve.message} at t = {ta:.6g}"
            break
        rhs = model.rhs_function(ps)
        k0, h0 = _invariants(model, y, ps)
        guard_drift = max_drift is not None and _loads_free(ps)
        # chunks: fixed-step runs are checked every `stability_every` steps
        edges = [ta, tb]
        if fixed:
            n = max(1, math.ceil((tb - ta) / step - 1e-9))
            edges = [ta + j * step for j in range(0, n, stability_every)] + [tb]
        for j in range(len(edges) - 1):
            ca, cb = edges[j], edges[j + 1]
            if fixed:
                stab = stability_limit(rhs, ca, y, step)
                nfev_checks += stab.nfev
                checks.append(stab)
                if not stab.stable(step):
                    status = UNSTABLE_STEP
                    message = (f"step {step:.3g} exceeds the stability limit {stab.limit:.3g} of "
                               f"{method} at t = {ca:.6g} (largest |eigenvalue| "
                               f"{np.abs(stab.eigenvalues).max():.3g}, growth {stab.growth:.3g} "
                               "per step)")
                    break
            te, keep = _chunk_eval(t_eval, ca, cb, first=(i == 0 and j == 0))
            kwargs = {}
            if fixed:
                kwargs["step"] = step
                kwargs["check_stability"] = True
            if method in GEOMETRIC_METHODS:
                kwargs["quaternion"] = QUAT
            norm = None if method in ("LSODA", *GEOMETRIC_METHODS) else normalize_quaternion
            try:
                r = integrate(rhs, (ca, cb), y, method, rtol, atol, t_eval=te, renormalize=norm,
                              **kwargs)
            except singular as e:
                status, message = SINGULAR, str(e)
                break
            nfev += r.nfev
            rt, ry = r.t, r.y
            if t_eval is None and ts:
                rt, ry = rt[1:], ry[:, 1:]  # the previous chunk's last point
            if keep is not None:
                m = keep[: rt.size]
                rt, ry = rt[m], ry[:, m]
            ts.append(rt)
            ys.append(ry)
            if r.status != SUCCESS:
                status, message = r.status, r.message
                break
            y = r.y[:, -1]
            if method == "LSODA":
                y = normalize_quaternion(y)
            if guard_drift:
                k, h = _invariants(model, y, ps)
                drift = max(abs(k / k0 - 1), abs(h / h0 - 1) if h0 else abs(h))
                if drift > max_drift:
                    status = INVARIANT_DRIFT
                    message = (f"K or |H| drifted by {drift:.3g} (relative) > max_drift = "
                               f"{max_drift:.3g} by t = {cb:.6g}")
                    break
        done.append((ta, min(tb, float(ts[-1][-1])) if ts and ts[-1].size else ta))
        if status != SUCCESS:
            break
    seconds = time.perf_counter() - start
    return _run(model, ts, ys, segments, status, message or _DONE, nfev, nfev_checks, method,
                seconds, done, checks, max_cond)


_DONE = "The solver successfully reached the end of the integration interval."


def _singular_types():
    from rotor_example import model as _model

    exc = getattr(_model, "SingularMassMatrix", None)
    return exc if isinstance(exc, type) else ()


def _chunk_eval(t_eval, ca, cb, first):
    """The output times of the chunk ``[ca, cb]``, with ``cb`` appended (the
    chunk's end state is needed) and a mask of those that were asked for."""
    if t_eval is None:
        return None, None
    lo = t_eval >= ca if first else t_eval > ca
    te = t_eval[lo & (t_eval <= cb)]
    keep = np.ones(te.size, dtype=bool)
    if te.size == 0 or te[-1] != cb:
        te = np.append(te, cb)
        keep = np.append(keep, False)
    return te, keep


def _invariants(model, y, p):
    K, H = model.invariants(y[0], y[1:8], p)
    return float(K), float(np.linalg.norm(H))


def _run(model, ts, ys, segments, status, message, nfev, nfev_checks, method, seconds, done,
         checks, max_cond) -> Run:
    if ts:
        t = np.concatenate(ts)
        y = np.concatenate(ys, axis=1)
    else:
        t, y = np.zeros(0), np.zeros((15, 0))
    if method == "LSODA" and y.size:
        y[QUAT : QUAT + 4] /= np.linalg.norm(y[QUAT : QUAT + 4], axis=0)
    K, Hn, Hvec = np.zeros(0), np.zeros(0), np.zeros((3, 0))
    conds = np.zeros(0)
    if t.size:
        # K and H do not depend on the loads: any segment's params will do
        p = segments[0][2]
        K, Hvec = (np.asarray(v, dtype=float) for v in model.invariants(y[0], y[1:8], p))
        Hn = np.linalg.norm(Hvec, axis=0)
        idx = np.linspace(0, t.size - 1, min(t.size, 11)).astype(int)
        conds = np.array([solve_udot(*model.xy(y[0, i], y[1:8, i], p),
                                     max_cond=math.inf).cond for i in idx])
        if status == SUCCESS and not (np.all(np.isfinite(conds)) and conds.max() <= max_cond):
            status, message = SINGULAR, (f"X became singular or ill-conditioned (condition "
                                         f"number {conds.max():.3g})")
    theta = kinematics.theta(kinematics.direction_cosines(y[QUAT : QUAT + 4].T)) if t.size \
        else np.zeros(0)
    return Run(t, y, np.atleast_1d(theta), K, Hn, Hvec, status, message, nfev, conds, method,
               seconds, done, checks, nfev_checks)

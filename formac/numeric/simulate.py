"""A model's simulation: the run split at breakpoints and switches, with its guards.

:func:`simulate` (``Model.simulate``) checks every argument first (a
ValueError naming it, before the first right-hand side), then integrates from
0 to ``t_end`` with the one driver (:func:`formac.numeric.driver.integrate`),
one integration per *segment*: the run is split where a schedule's value or
slope jumps and where a ``switches`` entry changes parameters, the end state
of one segment the start of the next.  On each segment every scheduled
parameter is an affine function of t, so the right-hand side is smooth
inside each integration.

Guards, each ending the run with a status of :data:`formac.numeric.status.STATUS`
and the output so far (never garbage):

* the condition number of X at the start of every segment and at sampled
  output times (``max_cond``); a singular X at some state inside a step
  (:mod:`formac.numeric.solve`) stops the run with a message naming t;
* for ``RK4`` and ``LieRK4``, the stability limit from a finite-difference
  Jacobian at the start of every segment and every ``stability_every``
  steps, and each step's own ``h rho`` estimate;
* with ``max_drift``, the relative change of each conserved output, checked
  at the end of every segment (and every ``stability_every`` fixed steps).

Outputs: the output times are exact (``t_k = k * output_step`` computed in
decimal, default 1 s, and ``t_end``), or ``t_eval``; the model's outputs are
evaluated there in one batch, with the parameters of the segment that
produced each sample.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from formac.numeric import validate
from formac.numeric.driver import integrate
from formac.numeric.integrators import method_and_step
from formac.numeric.labels import Names
from formac.numeric.result import Result, relative_change, relative_drift
from formac.numeric.solve import MAX_COND, condition, solve_udot
from formac.numeric.stability import stability_limit
from formac.numeric.status import DONE, INVARIANT_DRIFT, SINGULAR, SUCCESS, UNSTABLE_STEP

__all__ = ["simulate"]


class _Segment:
    """One interval with one parameter set: ``p`` the vector, ``dynamic`` the
    affine schedules ``[(positions, a, b)]``."""

    def __init__(self, ta, tb, p, schedules) -> None:
        self.ta, self.tb, self.p = ta, tb, p
        self.dynamic = []
        for pos, s in schedules:
            a, b = (np.atleast_1d(v).astype(float) for v in s.affine(ta, tb))
            self.dynamic.append((pos, a, b))

    def params(self, t) -> list:
        """The parameter vector at ``t`` (floats, or arrays for an array ``t``)."""
        p = list(self.p)
        for pos, a, b in self.dynamic:
            for k, ak, bk in zip(pos, a.tolist(), b.tolist(), strict=True):
                p[k] = ak + bk * t
        return p

    def functions(self) -> list:
        """``[(positions, g)]`` with ``g(t)`` the values: for the right-hand side."""
        out = []
        for pos, a, b in self.dynamic:
            if not np.any(b):
                continue
            al, bl = a.tolist(), b.tolist()
            out.append((pos, lambda t, al=al, bl=bl: [x + y * t for x, y in
                                                      zip(al, bl, strict=True)]))
        return out

    def constant(self) -> list:
        """``p`` with the schedules that are constant on the segment put in."""
        p = list(self.p)
        for pos, a, b in self.dynamic:
            if not np.any(b):
                for k, ak in zip(pos, a.tolist(), strict=True):
                    p[k] = ak
        return p


@dataclass
class _Options:
    """A simulation's arguments, checked and normalised."""

    p0: np.ndarray
    y0: np.ndarray
    t_end: float
    method: object  # integrators.Method
    step: float | None
    rtol: float
    atol: object
    times: np.ndarray
    wanted: list  # output labels
    rows: tuple  # integrals carried as states
    all_cond: bool
    schedules: list
    params_at: list  # [(t, parameter vector from t on)]
    max_drift: float | None
    max_cond: float
    stability_every: int


def _options(model, params, initial, t_end, method, rtol, atol, step, t_eval, output_step,
             outputs, schedules, switches, progress, project, max_drift, max_cond,
             stability_every) -> _Options:
    """The validation pass: everything checked and normalised, nothing evaluated."""
    p0 = model.params(params)
    y0 = model.state(initial)
    t_end = model.t_end if t_end is None else validate.number("t_end", t_end, positive=True)
    m, step = method_and_step(method, step)
    if m.quaternions and not model.quaternions:
        raise ValueError(f"`method` {method!r} moves quaternion blocks; the model "
                         f"{model.name} declares none (use 'RK4')")
    rtol = validate.number("rtol", rtol, positive=True)
    times = validate.output_times(t_end, output_step, t_eval)
    wanted, rows, all_cond = carried(model, outputs)
    atol = validate.atol_value(atol, y0.size + len(rows))
    sched = model.schedules(schedules)
    p = p0
    params_at = []
    for t_switch, change in validate.switches(switches, t_end):
        p = model.params({**dict(zip(model.parameters, p.tolist(), strict=True)), **change})
        params_at.append((t_switch, p))
    validate.callable_or_none("progress", progress)
    if not isinstance(project, bool):
        raise ValueError(f"`project` must be true or false, got {validate.shown(project)}")
    if max_drift is not None:
        max_drift = validate.number("max_drift", max_drift, positive=True)
    return _Options(p0, y0, t_end, m, step, rtol, atol, times, wanted, rows, all_cond, sched,
                    params_at, max_drift, validate.number("max_cond", max_cond, positive=True),
                    validate.integer("stability_every", stability_every, minimum=1))


def carried(model, outputs):
    """``(output labels, integral rows, cond at every time)`` of ``outputs``:
    what a run of ``model`` computes and carries for them (the integral rows
    are state rows, so they are in the error norm; a sweep carries the same
    ones, to take the steps of the one-at-a-time run)."""
    if outputs is None:
        return list(model.outputs), model.integral_rows(True), False
    if isinstance(outputs, str):
        outputs = [outputs]
    out_names, int_names = Names(model.outputs), Names(model.integrals)
    labels, ints, all_cond = [], [], False
    for name in outputs:
        if name == "cond":
            all_cond = True
        elif isinstance(name, str) and name in out_names:
            labels += [model.outputs[i] for i in out_names.positions(name)]
        elif isinstance(name, str) and name in int_names:
            ints += [model.integrals[i] for i in int_names.positions(name)]
        elif not (isinstance(name, str) and name in Names(model.state_labels)):
            raise ValueError(f"`outputs`: unknown output {name!r}; the model has "
                             f"{Names(model.outputs + model.integrals).describe()} (and cond)")
    return list(dict.fromkeys(labels)), model.integral_rows(ints), all_cond


def segments(t_end, p0, sched, params_at=()) -> list:
    """The :class:`_Segment` s of a run from 0 to ``t_end``: split where a
    schedule of ``sched`` has a breakpoint and at the switches ``params_at``
    (``[(t, parameter vector)]``); ``p0`` the parameter vector (floats, or
    arrays over a batch)."""
    edges = {0.0, t_end}
    edges.update(t for _, s in sched for t in s.breakpoints() if 0.0 < t < t_end)
    edges.update(t for t, _ in params_at)
    out = []
    for ta, tb in pairwise(sorted(edges)):
        p = p0
        for t_switch, q in params_at:
            if t_switch <= ta:
                p = q
        out.append(_Segment(ta, tb, list(p), sched))
    return out


def step_edges(fixed_step: bool, ta: float, tb: float, step, every: int) -> list:
    """Where the integration of the segment ``[ta, tb]`` restarts: a fixed-step
    run every ``every`` steps (its stability checks), another not at all."""
    if not fixed_step:
        return [ta, tb]
    n = max(1, math.ceil((tb - ta) / step - 1e-9))
    return [ta + j * step for j in range(0, n, every)] + [tb]


def _chunk_times(times, ca, cb, first):
    """The output times of ``[ca, cb]`` (``(ca, cb]`` unless ``first``), with
    ``cb`` appended (the chunk's end state is needed), and which were asked for."""
    lo = times >= ca if first else times > ca
    te = times[lo & (times <= cb)]
    keep = np.ones(te.size, dtype=bool)
    if te.size == 0 or te[-1] != cb:
        te = np.append(te, cb)
        keep = np.append(keep, False)
    return te, keep


def _reduced(model, X, Y):
    if model.locked:
        free = list(model.free)
        return np.asarray(X)[np.ix_(free, free)], np.asarray(Y)[free]
    return X, Y


def _conserved(model, y, p, t) -> list:
    outs = model.code.outputs(t, y.tolist(), p)
    return [float(outs[model.outputs.index(c)]) for c in model.conserved]


def _drift(now, start) -> float:
    return float(np.max(relative_change(now, start)))


def simulate(model, params=None, *, initial=None, t_end=None, method: str = "DOP853",
             rtol: float = 1e-10, atol=1e-12, step: float | None = None, t_eval=None,
             output_step=None, outputs=None, schedules=None, switches=(), progress=None,
             project: bool = True, max_drift: float | None = None,
             max_cond: float = MAX_COND, stability_every: int = 500) -> Result:
    """Simulate ``model`` from t = 0 to ``t_end``.

    Parameters
    ----------
    params : dict, optional
        Parameter values (labels or families) over the standard ones.
    initial : dict or sequence, optional
        Initial values (labels or families) over the standard ones, or the
        whole state (coordinates, then speeds).
    t_end : float, optional
        The end time (default the model's).
    method : str
        A method of :data:`formac.numeric.integrators.METHODS`.
    rtol, atol : float
        Tolerances of the adaptive methods.
    step : float
        The step of the fixed-step methods (required by them only).
    t_eval : array_like, optional
        Output times in ``[0, t_end]``, strictly increasing (else
        ``output_step``, default 1 s).
    output_step : float, optional
        Exact output times ``k * output_step`` and ``t_end``.
    outputs : sequence of str, optional
        What to compute beyond the state: output labels or families,
        integrals (each one more state), ``"cond"`` (condition numbers at
        every output time); default every output and integral.
    schedules : dict, optional
        ``{parameter: Schedule}``: parameters in time.
    switches : sequence of (float, dict)
        Parameter changes ``(t, {name: value})`` at increasing times in
        ``(0, t_end)``.
    progress : callable, optional
        ``progress(t)`` after every accepted step.
    project : bool
        Project the quaternion blocks to unit norm between steps.
    max_drift : float, optional
        Stop with status -5 when a conserved output changes by more than
        this (relative) within a segment.
    max_cond : float
        Largest condition number of X accepted.
    stability_every : int
        Fixed-step runs check the stability limit every so many steps.

    Returns
    -------
    Result
        Failures are a negative ``status`` with a ``message``.
    """
    o = _options(model, params, initial, t_end, method, rtol, atol, step, t_eval, output_step,
                 outputs, schedules, switches, progress, project, max_drift, max_cond,
                 stability_every)
    m, step, rows = o.method, o.step, o.rows
    segs = segments(o.t_end, o.p0, o.schedules, o.params_at)
    y = np.concatenate([o.y0, np.zeros(len(rows))])
    ts, ys, where = [], [], []  # samples, and the segment of each
    nfev = nfev_checks = 0
    checks, done = [], []
    status, message, cond0 = SUCCESS, DONE, None
    start = time.perf_counter()
    for i, seg in enumerate(segs):
        ta, tb = seg.ta, seg.tb
        p_start = seg.params(ta)
        X, Y = _reduced(model, *model.code.rhs(ta, y.tolist(), p_start)[:2])
        solve = solve_udot(X, Y, model.spd, o.max_cond)
        if i == 0:
            cond0 = solve.cond
        if not solve.success:
            status, message = SINGULAR, f"{solve.message} at t = {ta:.6g}"
            break
        f = model.function(seg.constant(), seg.functions(), rows)
        guard = o.max_drift is not None and bool(model.conserved)
        c0 = _conserved(model, y, p_start, ta) if guard else None
        edges = step_edges(m.fixed_step, ta, tb, step, o.stability_every)
        for j, (ca, cb) in enumerate(pairwise(edges)):
            if m.rk4_stability:
                stab = stability_limit(f, ca, y, step)
                nfev_checks += stab.nfev
                checks.append(stab)
                if not stab.stable(step):
                    status, message = UNSTABLE_STEP, stab.message(step, m.name)
                    break
            te, keep = _chunk_times(o.times, ca, cb, first=(i == 0 and j == 0))
            run = integrate(f, (ca, cb), y, m.name, rtol=o.rtol, atol=o.atol,
                            step=step if m.fixed_step else None, t_eval=te,
                            quaternions=model.quaternions, project=project, progress=progress,
                            check_stability=m.rk4_stability)
            nfev += run.nfev
            mask = keep[: run.t.size]
            ts.append(run.t[mask])
            ys.append(run.y[:, mask])
            where.append(np.full(int(mask.sum()), i))
            if not run.success:
                status, message = run.status, run.message
                break
            y = run.y_last
            if guard:
                drift = _drift(_conserved(model, y, seg.params(cb), cb), c0)
                if drift > o.max_drift:
                    status = INVARIANT_DRIFT
                    message = (f"the conserved outputs drifted by {drift:.3g} (relative) > "
                               f"max_drift = {o.max_drift:.3g} by t = {cb:.6g}")
                    break
        done.append((ta, float(ts[-1][-1]) if ts and ts[-1].size else ta))
        if status != SUCCESS:
            break
    seconds = time.perf_counter() - start
    res = Result(method=m.name, nfev=int(nfev), nfev_checks=int(nfev_checks), seconds=seconds,
                 segments=done, stability=checks)
    return _result(model, o, res, segs, ts, ys, where, status, message, cond0)


def _result(model, o: _Options, res: Result, segments, ts, ys, where, status, message,
            cond0) -> Result:
    """``res`` completed: the samples, the outputs, the condition numbers, the drift."""
    rows, wanted = o.rows, o.wanted
    n = len(model.coordinates) + len(model.speeds) + len(rows)
    t = np.concatenate(ts) if ts else np.zeros(0)
    y = np.concatenate(ys, axis=1) if ys else np.zeros((n, 0))
    seg_of = np.concatenate(where).astype(int) if where else np.zeros(0, dtype=int)
    labels = list(model.coordinates + model.speeds) + [model.integrals[k] for k in rows]
    res.update(t=t, y=y)
    for k, label in enumerate(labels):
        res[label] = y[k]
    cond = np.array([cond0]) if (cond0 is not None and not t.size) else np.zeros(0)
    drift = {}
    if t.size:
        p = _sample_params(model, segments, seg_of, t)
        values = model.output_values(t, y, p, set(wanted) | set(model.conserved))
        for label in wanted:
            res[label] = values[label]
        labels += wanted
        drift = {c: relative_drift(values[c]) for c in model.conserved}
        idx = np.arange(t.size) if o.all_cond else \
            np.unique(np.linspace(0, t.size - 1, min(t.size, 11)).astype(int))
        cond = np.array([_cond_at(model, t[i], y[:, i], [pk if np.ndim(pk) == 0 else pk[i]
                                                          for pk in p]) for i in idx])
        if status == SUCCESS and not (np.all(np.isfinite(cond)) and cond.max() <= o.max_cond):
            k = int(np.argmax(~np.isfinite(cond) | (cond > o.max_cond)))
            status, message = SINGULAR, (f"X became singular or ill-conditioned (condition "
                                         f"number {cond[k]:.3g}) by t = {t[idx[k]]:.6g}")
    res.update(status=int(status), message=message, success=status == SUCCESS, cond=cond,
               drift=drift, labels=tuple(labels))
    return res


def _sample_params(model, segments, seg_of, t) -> list:
    """Per parameter: a float, or an array over the samples (switched or scheduled)."""
    if not (model.parameters and t.size):
        return []
    P = np.empty((len(model.parameters), t.size))
    for i, seg in enumerate(segments):
        sel = seg_of == i
        if sel.any():
            P[:, sel] = np.array([np.broadcast_to(v, (int(sel.sum()),))
                                  for v in seg.params(t[sel])])
    return [row[0].item() if np.all(row == row[0]) else row for row in P]


def _cond_at(model, t, y, p) -> float:
    X, _ = _reduced(model, *model.code.rhs(float(t), y.tolist(), [float(v) for v in p])[:2])
    return condition(X, model.spd)

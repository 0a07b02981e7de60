"""Work-precision: what accuracy costs in time, for any model or problem.

For each problem, each method is run over a ladder of tolerances (adaptive
methods, ``atol = rtol / 100``) or of step sizes (fixed-step methods); each
point records the error against a reference, the wall time (median of
repeats), the right-hand-side calls and the drift of the conserved
quantities.  Like the SciML work-precision diagrams, the plots show error
against time and against right-hand-side calls on log-log axes, one line
per method.

A :class:`Problem` is a right-hand side, an initial state, output times and a
``score`` of a run; :func:`model_problem` builds one from any
:class:`~formac.numeric.model.Model` (error of an output or of the state
against a tight DOP853 reference; drift of the conserved outputs and of the
quaternion norms), and a client can build its own with its own score (a
closed form, say; its reference runs through :func:`integrate`).  Every run
goes through the one driver, :func:`formac.numeric.driver.integrate`
(``integrate`` here); the quaternion blocks are projected
between steps unless ``project=False`` (LSODA's output is normalised, LieRK4
needs nothing).  "RHS calls" counts every call of the right-hand side,
including finite-difference Jacobians and the re-evaluation after each
projection; wall time covers the integration only.
"""

from __future__ import annotations

import math
import os
import platform
import statistics
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from formac.numeric.driver import integrate
from formac.numeric.integrators import METHODS
from formac.numeric.quaternion import Blocks
from formac.numeric.result import drift_series, relative_drift
from formac.numeric.status import STATUS
from formac.numeric.validate import exact_times

__all__ = ["ATOL_FACTOR", "DEFAULT_LEVELS", "Point", "Problem", "default_ladders",
           "format_table", "format_winners", "integrate", "jsonable", "machine",
           "model_problem", "plot_problem", "report", "run_point", "run_problem", "thin",
           "winners"]

ATOL_FACTOR = 1e-2  # atol = rtol * ATOL_FACTOR
DEFAULT_LEVELS = tuple(10.0**-k for k in range(2, 11))
REFERENCE = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-15}


def _tols(hi, lo):
    return [10.0**-k for k in range(hi, lo + 1)]


_STEPS = [0.5, 0.25, 0.125, 0.05, 0.025, 0.0125, 0.005]
#: The settings of each method in a default sweep.
LADDERS = {
    "RK45": _tols(3, 11), "DOP853": _tols(4, 12), "LSODA": _tols(4, 12), "RK23": _tols(3, 8),
    "Radau": _tols(4, 10), "BDF": _tols(4, 10), "RK4": _STEPS, "LieRK4": _STEPS,
    "Midpoint": [0.25, 0.1, 0.05, 0.025, 0.01, 0.005],
}


def default_ladders(methods=None, quaternions: bool = True) -> dict:
    """``{method: settings}`` of :data:`LADDERS` (``LieRK4`` only with quaternions)."""
    names = list(LADDERS) if methods is None else list(methods)
    return {m: list(LADDERS[m]) for m in names if quaternions or not METHODS[m].quaternions}


@dataclass
class Point:
    """One run of a work-precision sweep."""

    problem: str
    method: str
    setting: float  # rtol (adaptive) or step (fixed)
    kind: str  # "rtol" or "step"
    error: float  # the problem's error measure (nan for a drift-only problem)
    final_error: float
    seconds: float  # median of the repeats
    seconds_all: list
    rhs_calls: int
    nfev: int  # as the solver reports it
    drift: dict
    status: int
    message: str
    series: dict = field(default_factory=dict)  # drift vs time (drift-only problems)

    def error_text(self) -> str:
        """The error as a progress line shows it, or why there is none."""
        if self.status != 0:
            return f"failed: {self.status_text()}"
        return f"error {self.error:.2e}" if math.isfinite(self.error) else "drift only"

    def status_text(self) -> str:
        """``ok``, or ``status N (name): message`` of a failed run."""
        if self.status == 0:
            return "ok"
        return f"status {self.status} ({STATUS.get(self.status, 'unknown')}): {self.message[:40]}"


@dataclass
class Problem:
    """A right-hand side, where it starts, and how to score a run.

    ``score(y) -> (error, final_error, drift dict)`` with ``y`` the states at
    ``t_eval`` (quaternions normalised); ``series(y) -> {name: list}`` for a
    drift-only problem (``y`` as the run returned it).
    """

    name: str
    title: str
    t_end: float
    t_eval: np.ndarray
    y0: np.ndarray
    rhs: object
    quaternions: tuple
    error_label: str
    score: object
    reference: dict = field(default_factory=dict)
    series: object = None


def _counted(f):
    calls = [0]

    def g(t, y):
        calls[0] += 1
        return f(t, y)

    g.finite_checked = getattr(f, "finite_checked", False)
    return g, calls


def _solve(problem: Problem, method: str, setting: float, rhs=None, project: bool = True):
    m = METHODS[method]
    kwargs = {"step": setting} if m.fixed_step else {"rtol": setting,
                                                      "atol": setting * ATOL_FACTOR}
    return integrate(problem.rhs if rhs is None else rhs, (0.0, problem.t_end), problem.y0,
                     method, t_eval=problem.t_eval, quaternions=problem.quaternions,
                     project=project, **kwargs)


def run_point(problem: Problem, method: str, setting: float, repeats: int = 3,
              max_repeat_seconds: float = 2.0, project: bool = True) -> Point:
    """Run one point ``repeats`` times (once more only while a run is quicker
    than ``max_repeat_seconds``) and score the last run.  Quaternions that were
    not projected are normalised before scoring; the drift of their norm is
    reported as it was."""
    times = []
    for _ in range(max(1, repeats)):
        rhs, calls = _counted(problem.rhs)
        t0 = time.perf_counter()
        r = _solve(problem, method, setting, rhs, project)
        times.append(time.perf_counter() - t0)
        if times[-1] > max_repeat_seconds:
            break
    kind = "step" if METHODS[method].fixed_step else "rtol"
    nan = math.nan
    if r.status != 0 or r.y.shape[1] != problem.t_eval.size:
        return Point(problem.name, method, setting, kind, nan, nan, statistics.median(times),
                     times, calls[0], r.nfev, {}, r.status, r.message)
    blocks = Blocks(problem.quaternions)
    y = blocks.normalize(r.y) if blocks else r.y
    error, final_error, drift = problem.score(y)
    if blocks:
        drift["quat_norm"] = blocks.norm_error(r.y)
    series = problem.series(r.y) if problem.series is not None else {}
    return Point(problem.name, method, setting, kind, error, final_error,
                 statistics.median(times), times, calls[0], r.nfev, drift, r.status, r.message,
                 series)


def model_problem(model, name: str | None = None, *, params=None, initial=None,
                  t_end: float | None = None, dt: float = 0.5, error: str | None = None,
                  reference: bool = True, title: str | None = None) -> Problem:
    """A work-precision problem of ``model``.

    Parameters
    ----------
    name, title : str, optional
        Default the model's name and a description.
    params, initial : optional
        As :meth:`~formac.numeric.model.Model.simulate`.
    t_end, dt : float
        The run, and the step of its output grid.
    error : str, optional
        An output label (``"THETA"``): the error is ``max_t |out - out_ref|``;
        default the state's, ``max |y - y_ref| / max(1, |y_ref|)``.
    reference : bool
        Without a reference the problem scores drift only (and records the
        drift against time: ``series``).
    """
    t_end = model.t_end if t_end is None else float(t_end)
    p = model.params(params)
    rhs = model.rhs(p)
    y0 = model.state(initial)
    t_eval = exact_times(dt, t_end)
    blocks = Blocks(model.quaternions)
    title = title or f"{model.name}, {t_end:g} s"

    def outputs(y):
        return model.output_values(t_eval, y, p.tolist())

    def drift(y):
        values = outputs(y)
        return {c: relative_drift(values[c]) for c in model.conserved}

    if error is not None and error not in model.outputs:
        raise ValueError(f"`error`: {error!r} is no output of {model.name}; it has "
                         f"{', '.join(model.outputs)}")
    name = name or model.name
    if not reference:
        def series(y):
            values = outputs(blocks.normalize(y) if blocks else y)
            out = {"t": t_eval.tolist()}
            for c in model.conserved:
                out[c] = drift_series(values[c]).tolist()
            if blocks:
                out["quat_norm"] = [blocks.norm_error(y[:, [i]]) for i in range(y.shape[1])]
            return out

        return Problem(name, title, t_end, t_eval, y0, rhs, model.quaternions,
                       "none: drift only", lambda y: (math.nan, math.nan, drift(y)),
                       series=series)
    ref = integrate(rhs, (0.0, t_end), y0, REFERENCE["method"], rtol=REFERENCE["rtol"],
                    atol=REFERENCE["atol"], t_eval=t_eval, quaternions=model.quaternions)
    check = integrate(rhs, (0.0, t_end), y0, "DOP853", rtol=1e-12, atol=1e-14, t_eval=t_eval,
                      quaternions=model.quaternions)
    if not (ref.success and check.success):
        raise ValueError(f"the reference run of {name} failed: {ref.message or check.message}")
    scale = np.maximum(1.0, np.abs(ref.y))
    ref_out = outputs(ref.y)[error] if error else None

    def measure(y):
        if error is None:
            return float(np.max(np.abs(y - ref.y) / scale))
        return float(np.max(np.abs(outputs(y)[error] - ref_out)))

    def score(y):
        final = float(np.max(np.abs(y[:, -1] - ref.y[:, -1]) / scale[:, -1]))
        return measure(y), final, drift(y)

    label = f"max |{error} - {error}_ref|" if error else "max |y - y_ref| / max(1, |y_ref|)"
    return Problem(name, title, t_end, t_eval, y0, rhs, model.quaternions, label, score,
                   {**REFERENCE, "nfev": ref.nfev, "error_vs_rtol_1e-12": measure(check.y)})


def run_problem(problem: Problem, ladders: dict, repeats: int = 3,
                max_repeat_seconds: float = 2.0, progress=None, project: bool = True) -> list:
    """Every point of ``ladders`` (``{method: [settings]}``) for ``problem``."""
    points = []
    for method, settings in ladders.items():
        for s in settings:
            pt = run_point(problem, method, s, repeats, max_repeat_seconds, project)
            points.append(pt)
            if progress is not None:
                progress(pt)
    return points


def winners(points, levels=DEFAULT_LEVELS) -> list:
    """For each error level, the quickest successful point of each method that
    reaches it (ranked by time), and the same ranked by RHS calls."""
    def row(p):
        return {"method": p.method, "setting": p.setting, "kind": p.kind,
                "seconds": p.seconds, "rhs_calls": p.rhs_calls, "error": p.error}

    out = []
    for level in levels:
        ok = [p for p in points if p.status == 0 and p.error <= level]
        best, fewest = {}, {}
        for p in ok:
            if p.method not in best or p.seconds < best[p.method].seconds:
                best[p.method] = p
            if p.method not in fewest or p.rhs_calls < fewest[p.method].rhs_calls:
                fewest[p.method] = p
        out.append({"level": level,
                    "ranking": [row(p) for p in sorted(best.values(), key=lambda p: p.seconds)],
                    "by_rhs_calls": [row(p) for p in sorted(fewest.values(),
                                                            key=lambda p: p.rhs_calls)]})
    return out


# -- output ------------------------------------------------------------------------------------
def _fmt_setting(kind, setting) -> str:
    return f"{setting:.0e}" if kind == "rtol" else f"h={setting:g}"


def format_table(problem: Problem, points) -> str:
    """One line per point: setting, errors, time, calls, drifts, status."""
    lines = [f"== {problem.name}: {problem.title}", f"   error: {problem.error_label}"]
    keys = list(dict.fromkeys(k for p in points for k in p.drift))
    has_err = any(math.isfinite(p.error) for p in points)
    head = (f"{'method':<9}{'setting':>9}" + (f"{'error':>10}{'final':>10}" if has_err else "")
            + f"{'time ms':>10}{'rhs calls':>11}" + "".join(f"{k[:9]:>10}" for k in keys)
            + "  status")
    lines.append(head)
    for p in points:
        cells = "".join(f"{p.drift[k]:10.1e}" if k in p.drift else f"{'-':>10}" for k in keys)
        errors = (f"{p.error:10.2e}{p.final_error:10.2e}" if p.status == 0 else
                  f"{'failed':>10}{'-':>10}")  # a failed run has no error: its status says why
        lines.append(f"{p.method:<9}{_fmt_setting(p.kind, p.setting):>9}"
                     + (errors if has_err else "")
                     + f"{1e3 * p.seconds:10.1f}{p.rhs_calls:11d}{cells}  " + p.status_text())
    return "\n".join(lines)


def format_winners(problem: Problem, table) -> str:
    """The quickest method per error level, the runner-up and the fewest calls."""
    lines = [f"-- {problem.name}: quickest method to reach each error level "
             f"({problem.error_label})"]
    for row in table:
        r = row["ranking"]
        if not r:
            lines.append(f"   {row['level']:.0e}: no method reached it")
            continue
        w = r[0]
        line = (f"   {row['level']:.0e}: {w['method']} ({_fmt_setting(w['kind'], w['setting'])})"
                f" {1e3 * w['seconds']:.1f} ms, {w['rhs_calls']} rhs calls")
        if len(r) > 1:
            ru = r[1]
            line += (f"; next {ru['method']} ({_fmt_setting(ru['kind'], ru['setting'])}) "
                     f"{1e3 * ru['seconds']:.1f} ms (x{ru['seconds'] / w['seconds']:.1f})")
        c = row["by_rhs_calls"][0]
        line += f"; fewest calls: {c['method']} ({c['rhs_calls']})"
        lines.append(line)
    return "\n".join(lines)


_STYLE = {"RK45": "o-", "DOP853": "s-", "LSODA": "^-", "Radau": "v-", "BDF": "D-",
          "RK23": "<-", "RK4": "x--", "LieRK4": "*--", "Midpoint": "P--"}


def plot_problem(problem: Problem, points, folder) -> list:
    """PNG plots (needs matplotlib): error vs time and vs RHS calls (log-log),
    or, for a drift-only problem, drift vs time.  Returns the written paths;
    every file is written atomically."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from formac.numeric.files import write_atomic

    folder = Path(folder)
    by_method: dict = {}
    for p in points:
        if p.status == 0:
            by_method.setdefault(p.method, []).append(p)
    if problem.series is not None:
        keys = [k for k in (points[0].series if points and points[0].series else {}) if k != "t"]
        fig, axes = plt.subplots(1, max(1, len(keys)), figsize=(5.3 * max(1, len(keys)), 4.5),
                                 squeeze=False)
        for method, pts in by_method.items():
            for p in pts:
                t = np.asarray(p.series["t"])[1:]
                for ax, key in zip(axes[0], keys, strict=False):
                    v = np.maximum(np.asarray(p.series[key])[1:], 1e-17)
                    ax.loglog(t, v, _STYLE.get(method, "o-")[1:] or "-",
                              label=f"{method} {_fmt_setting(p.kind, p.setting)}")
        for ax, key in zip(axes[0], keys, strict=False):
            ax.set_xlabel("t (s)")
            ax.set_ylabel(f"drift of {key}")
            ax.set_title(f"{key}, {problem.title}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
        axes[0][0].legend(fontsize=7)
        path = folder / f"work_precision_{problem.name}_drift.png"
    else:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
        for method, pts in by_method.items():
            pts = sorted(pts, key=lambda p: p.error)
            err = np.maximum([p.error for p in pts], 1e-17)
            style = _STYLE.get(method, "o-")
            axes[0].loglog(err, [p.seconds for p in pts], style, label=method)
            axes[1].loglog(err, [p.rhs_calls for p in pts], style, label=method)
        for ax, ylabel in zip(axes, ("wall time (s, median)", "right-hand-side calls"),
                              strict=True):
            ax.set_xlabel(f"error: {problem.error_label}")
            ax.set_ylabel(ylabel)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_title(problem.title)
        axes[0].legend(fontsize=8)
        path = folder / f"work_precision_{problem.name}.png"
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    write_atomic(path, buf.getvalue(), parents=True)
    return [path]


def machine() -> dict:
    """Where the numbers were measured."""
    import numpy
    import scipy

    info = {"platform": platform.platform(), "python": platform.python_version(),
            "numpy": numpy.__version__, "scipy": scipy.__version__, "cpus": os.cpu_count()}
    if hasattr(os, "getloadavg"):
        info["loadavg"] = os.getloadavg()
    return info


def thin(point: dict, keep: int = 201) -> dict:
    """A point for the JSON: drift series subsampled to at most ``keep`` times."""
    series = point.get("series") or {}
    if series:
        n = len(series["t"])
        idx = np.unique(np.linspace(0, n - 1, min(n, keep)).astype(int))
        point["series"] = {k: [float(f"{v[i]:.4g}") for i in idx] for k, v in series.items()}
    return point


def jsonable(obj):
    """``obj`` with numpy numbers as Python ones and non-finite floats as None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.floating | np.integer):
        return jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def report(problems, ladders, *, repeats: int = 3, max_repeat_seconds: float = 2.0,
           progress=None, project: bool = True, plot=None, out=print) -> dict:
    """Run every problem over its ladders and print its table and winners.

    ``ladders`` is a dict ``{method: settings}`` or a function of the problem
    giving one; ``plot`` a folder for the PNGs.  Returns the JSON-able results.
    """
    started = time.perf_counter()
    results = {"machine": machine(), "problems": {}}
    for problem in problems:
        lad = ladders(problem) if callable(ladders) else ladders
        points = run_problem(problem, lad, repeats, max_repeat_seconds, progress, project)
        out(format_table(problem, points))
        entry = {"title": problem.title, "error": problem.error_label, "t_end": problem.t_end,
                 "reference": problem.reference, "points": [thin(asdict(p)) for p in points]}
        if problem.series is None:
            table = winners(points)
            out(format_winners(problem, table))
            entry["winners"] = table
        out("")
        results["problems"][problem.name] = entry
        if plot is not None:
            for path in plot_problem(problem, points, plot):
                out(f"wrote {path}")
    results["seconds"] = time.perf_counter() - started
    return jsonable(results)

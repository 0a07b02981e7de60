"""Work-precision: what accuracy costs in time (issue 6).

For each problem, each method is run over a ladder of tolerances (adaptive
methods, ``atol = rtol / 100``) or of step sizes (fixed-step methods); each
point records the error against a reference, the wall time (median of
repeats), the right-hand-side calls and the drift of the conserved
quantities.  Like the SciML work-precision diagrams, the plots show error
against time and error against right-hand-side calls on log-log axes, one
line per method.

Problems
--------
``rotor``
    The paper's simulation (``PAPER_PARAMS``, ``u4(0) = 1``), 100 s.  Error:
    ``max_t |theta - theta_ref|`` (rad) on a 0.5 s grid, and the final state's
    error ``max_i |y_i - y_ref,i| / max(1, |y_ref,i|)``; the reference is
    DOP853 at ``rtol = 1e-13, atol = 1e-15``.  Drift: ``K`` and ``|H|``
    (relative, max over the grid) and ``| |eps| - 1 |``.
``rigid``
    The torque-free asymmetric body ``I = (2, 1, 2/3)``, ``w0 = (cos 1.1, 0,
    sin 1.1)``, attitude from the identity, 100 s
    (:mod:`rotor_example.rigid_body`).  Error: ``max_t |w - w_exact|`` on a
    0.5 s grid against the Jacobi-elliptic closed form; final attitude error
    (angle, rad) against DOP853 at 1e-13.  Drift: energy, ``|H|``, the
    N-frame ``H`` vector (which tests the attitude) and ``| |eps| - 1 |``.
``long``
    The paper's case over 10^4 s (one run per point, a 10 s grid): drift of
    ``K``, ``|H|`` and ``|eps|`` per method.  The default runs one setting per
    method; ``--long`` runs more settings and adds Radau and BDF.

Methods: SciPy's RK45, DOP853, LSODA, Radau and BDF (through
:func:`rotor_example.integrate.integrate`; the Euler parameters are projected
to unit norm between steps except with LSODA, whose output quaternion is
normalized afterwards), the classical fixed-step RK4 (projected likewise)
and the structure-preserving ``LieRK4`` (commutator-free Lie-group RK4,
:mod:`rotor_example.geometric`; no projection).  The rigid body also gets
``Midpoint`` (implicit midpoint on the momentum form, exact energy and |H|).

"RHS calls" counts every call of the right-hand side, including the
finite-difference Jacobians of Radau, BDF and LSODA and the re-evaluation
after each projection (for ``Midpoint``: evaluations of ``m x I^-1 m``).
Wall time covers the integration only (not the reference, the error
computation or the model's derivation, which is cached).

Entry points: :func:`accuracy_main` (``python -m rotor_example accuracy``) and
``benchmarks/work_precision.py``; :func:`run_problem` for programs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from rotor_example import geometric, kinematics, rigid_body
from rotor_example.derivation import write_atomic
from rotor_example.integrate import integrate

__all__ = ["DEFAULT_LEVELS", "Point", "Problem", "accuracy_main", "make_problems", "run_problem",
           "winners"]

ADAPTIVE = ("RK45", "DOP853", "LSODA", "Radau", "BDF")
FIXED = ("RK4", "LieRK4", "Midpoint")
ALL_METHODS = ADAPTIVE + FIXED
ATOL_FACTOR = 1e-2  # atol = rtol * ATOL_FACTOR
DEFAULT_LEVELS = tuple(10.0**-k for k in range(2, 11))


def _tols(hi, lo):
    return [10.0**-k for k in range(hi, lo + 1)]


#: tolerances (adaptive) or steps (fixed) per problem and method: the default run
LADDERS = {
    "rotor": {
        "RK45": _tols(3, 11), "DOP853": _tols(4, 12), "LSODA": _tols(4, 12),
        "Radau": _tols(4, 10), "BDF": _tols(4, 10),
        "RK4": [0.5, 0.25, 0.125, 0.05, 0.025, 0.0125, 0.005],
        "LieRK4": [0.5, 0.25, 0.125, 0.05, 0.025, 0.0125, 0.005],
    },
    "rigid": {
        "RK45": _tols(3, 11), "DOP853": _tols(4, 12), "LSODA": _tols(4, 12),
        "Radau": _tols(4, 10), "BDF": _tols(4, 10),
        "RK4": [0.5, 0.25, 0.125, 0.05, 0.025, 0.0125, 0.005],
        "LieRK4": [0.5, 0.25, 0.125, 0.05, 0.025, 0.0125, 0.005],
        "Midpoint": [0.25, 0.1, 0.05, 0.025, 0.01, 0.005],
    },
    "long": {
        "DOP853": [1e-8], "RK45": [1e-7], "LSODA": [1e-8], "RK4": [0.2], "LieRK4": [0.2],
    },
}
#: ``--long``: the long problem's full ladder
LONG_FULL = {
    "DOP853": [1e-8, 1e-10, 1e-12], "RK45": [1e-8, 1e-10], "LSODA": [1e-8, 1e-10],
    "Radau": [1e-8], "BDF": [1e-8], "RK4": [0.25, 0.1, 0.05], "LieRK4": [0.25, 0.1, 0.05],
}


@dataclass
class Point:
    """One run of a work-precision sweep."""

    problem: str
    method: str
    setting: float  # rtol (adaptive) or step (fixed)
    kind: str  # "rtol" or "step"
    error: float  # the problem's error measure (nan for "long")
    final_error: float
    seconds: float  # median of the repeats
    seconds_all: list
    rhs_calls: int
    nfev: int  # as the solver reports it
    drift: dict
    status: int
    message: str
    series: dict = field(default_factory=dict)  # drift vs time ("long" only)


@dataclass
class Problem:
    """A work-precision problem: a right-hand side and how to score a run."""

    name: str
    title: str
    t_end: float
    t_eval: np.ndarray
    y0: np.ndarray
    rhs: object
    quaternion: int
    error_label: str
    score: object  # (y on t_eval) -> (error, final_error, drift dict)
    reference: dict = field(default_factory=dict)
    inertia: tuple | None = None  # the rigid body's, for "Midpoint"
    series: object = None  # (y) -> {name: array over t_eval}, for "long"


def _normalize_block(y, k):
    y = np.array(y, dtype=float)
    y[k : k + 4] /= np.linalg.norm(y[k : k + 4], axis=0)
    return y


def _counted(f):
    calls = [0]

    def g(t, y):
        calls[0] += 1
        return f(t, y)

    return g, calls


def _solve(problem: Problem, method: str, setting: float, rhs=None, project=True):
    """One integration of ``problem``; returns the IntegrationResult.

    ``project``: the Euler parameters are projected to unit norm between
    steps (not possible with LSODA; not needed by LieRK4 and Midpoint).
    Without it the SciPy methods run through plain ``solve_ivp``."""
    rhs = problem.rhs if rhs is None else rhs
    k = problem.quaternion
    span = (0.0, problem.t_end)
    if method == "Midpoint":
        if problem.inertia is None:
            raise ValueError("`method` 'Midpoint' needs the rigid-body problem")
        return geometric.midpoint_rigid_body(problem.inertia, problem.y0, span, setting,
                                             t_eval=problem.t_eval)
    if method == "LieRK4":
        return integrate(rhs, span, problem.y0, "LieRK4", 1.0, 0.0, t_eval=problem.t_eval,
                         step=setting, quaternion=k)
    norm = None if (method == "LSODA" or not project) else (lambda y: _normalize_block(y, k))
    if method == "RK4":
        return integrate(rhs, span, problem.y0, "RK4", 1.0, 0.0, t_eval=problem.t_eval,
                         renormalize=norm, step=setting)
    return integrate(rhs, span, problem.y0, method, setting, setting * ATOL_FACTOR,
                     t_eval=problem.t_eval, renormalize=norm)


def run_point(problem: Problem, method: str, setting: float, repeats: int = 3,
              max_repeat_seconds: float = 2.0, project: bool = True) -> Point:
    """Run one point ``repeats`` times (once more only while a run is quicker
    than ``max_repeat_seconds``) and score the last run.  Output quaternions
    that were not projected (LSODA, or ``project=False``) are normalized
    before scoring; the drift of their norm is reported as it was."""
    times = []
    for _ in range(max(1, repeats)):
        rhs, calls = _counted(problem.rhs)
        t0 = time.perf_counter()
        r = _solve(problem, method, setting, rhs, project)
        times.append(time.perf_counter() - t0)
        if times[-1] > max_repeat_seconds:
            break
    kind = "step" if method in FIXED else "rtol"
    rhs_calls = r.nfev if method == "Midpoint" else calls[0]
    nan = math.nan
    if r.status != 0 or r.y.shape[1] != problem.t_eval.size:
        return Point(problem.name, method, setting, kind, nan, nan, statistics.median(times),
                     times, rhs_calls, r.nfev, {}, r.status, r.message)
    k = problem.quaternion
    raw_norm = float(np.abs(np.linalg.norm(r.y[k : k + 4], axis=0) - 1).max())
    unprojected = method == "LSODA" or (not project and method in ("RK4", *ADAPTIVE))
    y = _normalize_block(r.y, k) if unprojected else r.y
    error, final_error, drift = problem.score(y)
    drift["quat_norm"] = raw_norm  # before LSODA's output is normalized
    series = problem.series(r.y) if problem.series is not None else {}  # raw |eps|
    return Point(problem.name, method, setting, kind, error, final_error,
                 statistics.median(times), times, rhs_calls, r.nfev, drift, r.status, r.message,
                 series)


# -- the problems ------------------------------------------------------------------------------
def _rotor_problem(model, name="rotor", t_end=100.0, dt=0.5, reference=True) -> Problem:
    from rotor_example.params import PAPER_PARAMS

    p = PAPER_PARAMS
    rhs = model.rhs_function(p)
    y0 = model.initial_state(0.0, (0, 0, 0, 1, 0, 0, 0), (0, 0, 0, 1), (0, 0, 0))
    t_eval = np.linspace(0.0, t_end, round(t_end / dt) + 1)

    def invariants(y):
        K, H = model.invariants(y[0], y[1:8], p)
        return np.asarray(K), np.linalg.norm(np.asarray(H), axis=0)

    def drift(y):
        K, H = invariants(y)
        return {"K": float(np.abs(K / K[0] - 1).max()), "H": float(np.abs(H / H[0] - 1).max()),
                "quat_norm": float(np.abs(np.linalg.norm(y[8:12], axis=0) - 1).max())}

    label = "max |theta - theta_ref| (rad)" if reference else "none: drift only"
    prob = Problem(name, "", t_end, t_eval, y0, rhs, 8, label, None)
    if not reference:
        prob.title = f"the paper's rotor spacecraft, {t_end:g} s"
        prob.score = lambda y: (math.nan, math.nan, drift(y))

        def series(y):
            K, H = invariants(y)
            return {"t": t_eval.tolist(), "K": np.abs(K / K[0] - 1).tolist(),
                    "H": np.abs(H / H[0] - 1).tolist(),
                    "quat_norm": np.abs(np.linalg.norm(y[8:12], axis=0) - 1).tolist()}

        prob.series = series
        return prob
    ref = integrate(rhs, (0.0, t_end), y0, "DOP853", 1e-13, 1e-15, t_eval=t_eval,
                    renormalize=lambda y: _normalize_block(y, 8))
    check = integrate(rhs, (0.0, t_end), y0, "DOP853", 1e-12, 1e-14, t_eval=t_eval,
                      renormalize=lambda y: _normalize_block(y, 8))
    theta_ref = _theta(ref.y)
    scale = np.maximum(1.0, np.abs(ref.y[:, -1]))

    def score(y):
        err = float(np.abs(_theta(y) - theta_ref).max())
        final = float((np.abs(y[:, -1] - ref.y[:, -1]) / scale).max())
        return err, final, drift(y)

    prob.title = f"the paper's rotor spacecraft, {t_end:g} s"
    prob.score = score
    prob.reference = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-15, "nfev": ref.nfev,
                      "theta_vs_rtol_1e-12": float(np.abs(_theta(check.y) - theta_ref).max()),
                      "theta_deg_every_10s": np.degrees(theta_ref[:: round(10 / dt)]).tolist()}
    return prob


def _theta(y):
    return kinematics.theta(kinematics.direction_cosines(y[8:12].T))


def _rigid_problem(t_end=100.0, dt=0.5) -> Problem:
    inertia = rigid_body.INERTIA
    rhs = rigid_body.rhs(inertia)
    y0 = rigid_body.initial_state(rigid_body.OMEGA0)
    t_eval = np.linspace(0.0, t_end, round(t_end / dt) + 1)
    exact = rigid_body.closed_form(inertia, rigid_body.OMEGA0, t_eval)
    ref = integrate(rhs, (0.0, t_end), y0, "DOP853", 1e-13, 1e-15, t_eval=t_eval,
                    renormalize=lambda y: _normalize_block(y, 3))
    e0 = rigid_body.energy(inertia, y0[:3])
    m0 = rigid_body.momentum(inertia, y0[:3])
    h0 = rigid_body.momentum_n(inertia, y0[:3], y0[3:])[:, 0]

    def score(y):
        err = float(np.abs(y[:3] - exact).max())
        q_ref, q = ref.y[3:, -1], y[3:, -1] / np.linalg.norm(y[3:, -1])
        rel = geometric.quat_mul((-q_ref[0], -q_ref[1], -q_ref[2], q_ref[3]), tuple(q))
        angle = 2.0 * math.asin(min(1.0, math.sqrt(sum(c * c for c in rel[:3]))))
        hn = rigid_body.momentum_n(inertia, y[:3], y[3:])
        drift = {
            "K": float(np.abs(rigid_body.energy(inertia, y[:3]) / e0 - 1).max()),
            "H": float(np.abs(rigid_body.momentum(inertia, y[:3]) / m0 - 1).max()),
            "H_n": float(np.abs(hn - h0[:, None]).max() / np.linalg.norm(h0)),
            "quat_norm": float(np.abs(np.linalg.norm(y[3:], axis=0) - 1).max()),
        }
        return err, angle, drift

    ref_err = float(np.abs(ref.y[:3] - exact).max())
    return Problem("rigid", f"torque-free rigid body I = (2, 1, 2/3), {t_end:g} s", t_end, t_eval,
                   y0, rhs, 3, "max |w - w_exact| (rad/s)", score,
                   {"omega": "closed form (scipy.special.ellipj)",
                    "attitude": "DOP853 rtol 1e-13", "reference_omega_error": ref_err},
                   inertia=inertia)


def make_problems(names, model=None, long_t_end=1e4):
    """The problems by name (``"rotor"``, ``"rigid"``, ``"long"``)."""
    out = []
    for name in names:
        if name == "rigid":
            out.append(_rigid_problem())
        elif name == "rotor":
            out.append(_rotor_problem(model))
        elif name == "long":
            out.append(_rotor_problem(model, "long", t_end=long_t_end, dt=10.0, reference=False))
        else:
            raise ValueError(f"`problems`: unknown {name!r}; allowed: rotor, rigid, long")
    return out


def run_problem(problem: Problem, ladders: dict, repeats=3, max_repeat_seconds=2.0,
                progress=None, project=True) -> list:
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
    """For each error level, the quickest successful point reaching it (and the
    quickest of every other method, for the runner-up)."""
    out = []
    for level in levels:
        best = {}
        for p in points:
            if p.status == 0 and p.error <= level:
                if p.method not in best or p.seconds < best[p.method].seconds:
                    best[p.method] = p
        fewest = {}
        for p in points:
            if p.status == 0 and p.error <= level:
                if p.method not in fewest or p.rhs_calls < fewest[p.method].rhs_calls:
                    fewest[p.method] = p

        def row(p):
            return {"method": p.method, "setting": p.setting, "kind": p.kind,
                    "seconds": p.seconds, "rhs_calls": p.rhs_calls, "error": p.error}

        out.append({
            "level": level,
            "ranking": [row(p) for p in sorted(best.values(), key=lambda p: p.seconds)],
            "by_rhs_calls": [row(p) for p in sorted(fewest.values(),
                                                    key=lambda p: p.rhs_calls)],
        })
    return out


# -- output ------------------------------------------------------------------------------------
def _fmt_setting(p):
    return f"{p.setting:.0e}" if p.kind == "rtol" else f"h={p.setting:g}"


def format_table(problem: Problem, points) -> str:
    lines = [f"== {problem.name}: {problem.title}", f"   error: {problem.error_label}"]
    has_hn = any("H_n" in p.drift for p in points)
    has_err = any(math.isfinite(p.error) for p in points)
    head = (f"{'method':<9}{'setting':>9}"
            + (f"{'error':>10}{'final':>10}" if has_err else "") + f"{'time ms':>10}"
            f"{'rhs calls':>11}{'K drift':>9}{'H drift':>9}"
            + (f"{'Hn drift':>9}" if has_hn else "") + f"{'|eps|-1':>9}  status")
    lines.append(head)
    for p in points:
        d = p.drift

        def g(k, d=d):
            return f"{d[k]:9.1e}" if k in d else f"{'-':>9}"

        lines.append(
            f"{p.method:<9}{_fmt_setting(p):>9}"
            + (f"{p.error:10.2e}{p.final_error:10.2e}" if has_err else "")
            + f"{1e3 * p.seconds:10.1f}{p.rhs_calls:11d}{g('K')}{g('H')}"
            + (g("H_n") if has_hn else "") + f"{g('quat_norm')}  "
            + ("ok" if p.status == 0 else f"{p.status}: {p.message[:40]}"))
    return "\n".join(lines)


def format_winners(problem: Problem, table) -> str:
    lines = [f"-- {problem.name}: quickest method to reach each error level "
             f"({problem.error_label})"]
    for row in table:
        r = row["ranking"]
        if not r:
            lines.append(f"   {row['level']:.0e}: no method reached it")
            continue
        w = r[0]
        s = f"{w['setting']:.0e}" if w["kind"] == "rtol" else f"h={w['setting']:g}"
        line = (f"   {row['level']:.0e}: {w['method']} ({s}) {1e3 * w['seconds']:.1f} ms, "
                f"{w['rhs_calls']} rhs calls")
        if len(r) > 1:
            ru = r[1]
            s2 = f"{ru['setting']:.0e}" if ru["kind"] == "rtol" else f"h={ru['setting']:g}"
            line += (f"; next {ru['method']} ({s2}) {1e3 * ru['seconds']:.1f} ms "
                     f"(x{ru['seconds'] / w['seconds']:.1f})")
        c = row["by_rhs_calls"][0]
        line += f"; fewest calls: {c['method']} ({c['rhs_calls']})"
        lines.append(line)
    return "\n".join(lines)


_STYLE = {"RK45": "o-", "DOP853": "s-", "LSODA": "^-", "Radau": "v-", "BDF": "D-",
          "RK4": "x--", "LieRK4": "*--", "Midpoint": "P--"}


def plot_problem(problem: Problem, points, folder: Path) -> list:
    """PNG plots: error vs time and vs RHS calls (log-log), or drift vs time
    for ``long``.  Returns the written paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    by_method = {}
    for p in points:
        if p.status == 0:
            by_method.setdefault(p.method, []).append(p)
    if problem.name == "long":
        fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
        for method, pts in by_method.items():
            for p in pts:
                t = np.asarray(p.series["t"])[1:]
                label = f"{method} {_fmt_setting(p)}"
                style = ":" if method == "LieRK4" else "-"  # RK4's K, H are the same
                for ax, key in zip(axes, ("K", "H", "quat_norm"), strict=True):
                    v = np.maximum(np.asarray(p.series[key])[1:], 1e-17)
                    ax.loglog(t, v, style, lw=2.5 if method == "LieRK4" else 1.5, label=label)
        titles = ("K drift", "|H| drift", "Euler-parameter norm")
        ylabels = ("|K(t) / K(0) - 1|", "||H|(t) / |H|(0) - 1|", "| |eps(t)| - 1 |")
        for ax, title, ylabel in zip(axes, titles, ylabels, strict=True):
            ax.set_xlabel("t (s)")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{title}, paper's case, {problem.t_end:g} s", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
        axes[0].legend(fontsize=7)
        axes[1].text(0.02, 0.02, "RK4 and LieRK4 coincide in K and |H| (they depend on q, u "
                     "only)", transform=axes[1].transAxes, fontsize=7)
        path = folder / "work_precision_long_drift.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return [path]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for method, pts in by_method.items():
        pts = sorted(pts, key=lambda p: p.error)
        err = np.maximum([p.error for p in pts], 1e-17)
        axes[0].loglog(err, [p.seconds for p in pts], _STYLE.get(method, "o-"), label=method)
        axes[1].loglog(err, [p.rhs_calls for p in pts], _STYLE.get(method, "o-"), label=method)
    for ax, ylabel in zip(axes, ("wall time (s, median)", "right-hand-side calls"), strict=True):
        ax.set_xlabel(f"error: {problem.error_label}")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(problem.title)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path = folder / f"work_precision_{problem.name}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)
    return written


def _machine():
    import numpy
    import scipy

    info = {"platform": platform.platform(), "python": platform.python_version(),
            "numpy": numpy.__version__, "scipy": scipy.__version__,
            "cpus": os.cpu_count()}
    if hasattr(os, "getloadavg"):
        info["loadavg"] = os.getloadavg()
    return info


def _parser():
    ap = argparse.ArgumentParser(
        prog="python -m rotor_example accuracy",
        description="Work-precision of the integrators: error vs time and vs RHS calls "
                    "(issue 6).")
    ap.add_argument("--problems", default="rotor,rigid,long",
                    help="comma-separated: rotor, rigid, long (default: all three)")
    ap.add_argument("--methods", default=",".join(ALL_METHODS),
                    help="comma-separated subset of " + ", ".join(ALL_METHODS))
    ap.add_argument("--repeats", type=int, default=3,
                    help="runs per point; the median time is reported (default 3)")
    ap.add_argument("--max-repeat-seconds", type=float, default=2.0,
                    help="a point whose run takes longer is not repeated (default 2)")
    ap.add_argument("--quick", action="store_true",
                    help="every other ladder point, one repeat, a 1000 s long run")
    ap.add_argument("--long", action="store_true",
                    help="the long problem's full ladder (all methods; several minutes)")
    ap.add_argument("--long-t-end", type=float, default=None,
                    help="duration of the long problem (default 1e4 s; 1e3 with --quick)")
    ap.add_argument("--json", metavar="PATH", help="write the results as JSON")
    ap.add_argument("--plot", metavar="DIR", help="write PNG plots (needs matplotlib)")
    ap.add_argument("--no-projection", action="store_true",
                    help="do not project the Euler parameters between steps (SciPy methods "
                         "then run through plain solve_ivp; the output is normalized)")
    ap.add_argument("--quiet", action="store_true", help="no per-point progress on stderr")
    return ap


def accuracy_main(argv=None) -> int:
    """``python -m rotor_example accuracy``: run the work-precision sweeps.

    Prints one table per problem and the quickest method per error level;
    ``--json PATH`` and ``--plot DIR`` write the results.  Returns the exit
    status (0, or 2 for bad arguments, reported on one line of stderr).
    """
    ap = _parser()
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:  # argparse has printed the usage / error
        return int(e.code or 0)
    names = [s for s in args.problems.split(",") if s]
    methods = [s for s in args.methods.split(",") if s]
    bad = [m for m in methods if m not in ALL_METHODS]
    bad_p = [n for n in names if n not in LADDERS]
    if bad or bad_p or args.repeats < 1 or not args.max_repeat_seconds > 0:
        what = (f"unknown method(s) {', '.join(bad)}" if bad else
                f"unknown problem(s) {', '.join(bad_p)}" if bad_p else
                "`--repeats` must be >= 1 and `--max-repeat-seconds` > 0")
        print(f"accuracy: error: {what}", file=sys.stderr)
        return 2
    if args.plot:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print("accuracy: error: --plot needs matplotlib (pip install formac[plot])",
                  file=sys.stderr)
            return 2
    long_t_end = args.long_t_end or (1e3 if args.quick else 1e4)
    repeats = 1 if args.quick else args.repeats
    model = None
    if {"rotor", "long"} & set(names):
        from rotor_example.model import load_model

        model = load_model()
    started = time.perf_counter()
    results = {"machine": _machine(), "options": vars(args), "problems": {}}
    out_text = []
    for problem in make_problems(names, model, long_t_end):
        ladders = LONG_FULL if (problem.name == "long" and args.long) else LADDERS[problem.name]
        ladders = {m: (v[::2] if args.quick and problem.name != "long" else v)
                   for m, v in ladders.items() if m in methods}

        def progress(pt):
            if not args.quiet:
                print(f"  {pt.problem:6} {pt.method:8} {_fmt_setting(pt):>9}  "
                      f"{1e3 * pt.seconds:9.1f} ms  error {pt.error:.2e}", file=sys.stderr)

        points = run_problem(problem, ladders, repeats, args.max_repeat_seconds, progress,
                             project=not args.no_projection)
        table = format_table(problem, points)
        print(table)
        entry = {"title": problem.title, "error": problem.error_label,
                 "t_end": problem.t_end, "reference": problem.reference,
                 "points": [_thin(asdict(p)) for p in points]}
        if problem.name != "long":
            w = winners(points)
            print(format_winners(problem, w))
            entry["winners"] = w
        print()
        out_text.append(table)
        results["problems"][problem.name] = entry
        if args.plot:
            for path in plot_problem(problem, points, Path(args.plot)):
                print(f"wrote {path}")
    results["seconds"] = time.perf_counter() - started
    print(f"total {results['seconds']:.1f} s")
    if args.json:
        path = Path(args.json)
        write_atomic(path, json.dumps(_jsonable(results), indent=1) + "\n")
        print(f"wrote {path}")
    return 0


def _thin(point: dict, keep: int = 201) -> dict:
    """A point for the JSON: drift series subsampled to at most ``keep`` times."""
    series = point.get("series") or {}
    if series:
        n = len(series["t"])
        idx = np.unique(np.linspace(0, n - 1, min(n, keep)).astype(int))
        point["series"] = {k: [float(f"{v[i]:.4g}") for i in idx] for k, v in series.items()}
    return point


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, np.floating | np.integer):
        return _jsonable(obj.item())
    return obj


if __name__ == "__main__":
    sys.exit(accuracy_main())

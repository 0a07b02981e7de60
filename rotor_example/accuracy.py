"""Work-precision of the rotor: what accuracy costs in time.

The rotor's problems for the general work-precision engine
(:mod:`formac.numeric.precision`), which runs every method over a ladder of
tolerances (adaptive methods, ``atol = rtol / 100``) or of steps (fixed-step
methods) through the one driver and scores each run:

``rotor``
    The paper's simulation, 100 s (:func:`~formac.numeric.precision.model_problem`
    of ``rotor.formac``).  Error: ``max_t |THETA - THETA_ref|`` (rad) on a
    0.5 s grid, and the final state's ``max_i |y_i - y_ref,i| / max(1,
    |y_ref,i|)``; the reference is DOP853 at ``rtol = 1e-13, atol = 1e-15``.
    Drift: the conserved ``KE`` and ``HABS`` (relative) and ``| |eps| - 1 |``.
``rigid``
    The torque-free body ``I = (2, 1, 2/3)``, ``w0 = (cos 1.1, 0, sin 1.1)``,
    100 s (:mod:`rotor_example.rigid_body`): a problem of its own, scored
    against the Jacobi-elliptic closed form.  Error: ``max_t |w - w_exact|``
    on a 0.5 s grid; final attitude error (angle, rad) against DOP853 at
    1e-13.  Drift: energy, ``|H|``, the N-frame ``H`` (which tests the
    attitude) and ``| |eps| - 1 |``.
``long``
    The paper's case over 10^4 s (a 10 s grid): drift only.  The default runs
    one setting per method; ``--long`` runs more and adds Radau and BDF.

Entry points: :func:`accuracy_main` (``python -m rotor_example accuracy``) and
``benchmarks/work_precision.py``; :func:`make_problems` for programs.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from formac.numeric import precision
from formac.numeric.files import write_atomic
from formac.numeric.quaternion import Blocks, quat_mul
from formac.numeric.validate import exact_times
from rotor_example import rigid_body

__all__ = ["ALL_METHODS", "LADDERS", "LONG_FULL", "accuracy_main", "make_problems",
           "run_problem"]

ALL_METHODS = ("RK45", "DOP853", "LSODA", "Radau", "BDF", "RK4", "LieRK4", "Midpoint")
#: The methods of each problem's default run, with the engine's settings.
LADDERS = {
    "rotor": precision.default_ladders(ALL_METHODS[:-1]),
    "rigid": precision.default_ladders(ALL_METHODS),
    "long": {"DOP853": [1e-8], "RK45": [1e-7], "LSODA": [1e-8], "RK4": [0.2], "LieRK4": [0.2]},
}
#: ``--long``: the long problem's full ladder
LONG_FULL = {
    "DOP853": [1e-8, 1e-10, 1e-12], "RK45": [1e-8, 1e-10], "LSODA": [1e-8, 1e-10],
    "Radau": [1e-8], "BDF": [1e-8], "RK4": [0.25, 0.1, 0.05], "LieRK4": [0.25, 0.1, 0.05],
}
#: ``--quick``: a check in seconds, not a measurement: these methods (unless
#: ``--methods`` names others), two settings each, the rotor and the rigid body
#: over 20 s, the long run over 100 s, one repeat.
QUICK = {"DOP853": [1e-6, 1e-10], "RK45": [1e-6, 1e-8], "RK4": [0.1, 0.025]}
QUICK_T_END, QUICK_LONG_T_END = 20.0, 100.0

run_problem = precision.run_problem


def _rigid_problem(t_end: float = 100.0, dt: float = 0.5) -> precision.Problem:
    inertia = rigid_body.INERTIA
    rhs = rigid_body.rhs(inertia)
    y0 = rigid_body.initial_state(rigid_body.OMEGA0)
    t_eval = exact_times(dt, t_end)
    blocks = ((3, 4, 5, 6),)
    exact = rigid_body.closed_form(inertia, rigid_body.OMEGA0, t_eval)
    ref = precision.integrate(rhs, (0.0, t_end), y0, "DOP853", rtol=1e-13, atol=1e-15,
                              t_eval=t_eval, quaternions=blocks)
    e0 = rigid_body.energy(inertia, y0[:3])
    m0 = rigid_body.momentum(inertia, y0[:3])
    h0 = rigid_body.momentum_n(inertia, y0[:3], y0[3:])[:, 0]

    def score(y):
        err = float(np.abs(y[:3] - exact).max())
        q_ref, q = ref.y[3:, -1], Blocks([range(4)]).normalize(y[3:, -1])
        rel = quat_mul((-q_ref[0], -q_ref[1], -q_ref[2], q_ref[3]), tuple(q))
        angle = 2.0 * math.asin(min(1.0, math.sqrt(sum(c * c for c in rel[:3]))))
        hn = rigid_body.momentum_n(inertia, y[:3], y[3:])
        drift = {
            "K": float(np.abs(rigid_body.energy(inertia, y[:3]) / e0 - 1).max()),
            "H": float(np.abs(rigid_body.momentum(inertia, y[:3]) / m0 - 1).max()),
            "H_n": float(np.abs(hn - h0[:, None]).max() / np.linalg.norm(h0)),
        }
        return err, angle, drift

    return precision.Problem(
        "rigid", f"torque-free rigid body I = (2, 1, 2/3), {t_end:g} s", t_end, t_eval, y0,
        rhs, blocks, "max |w - w_exact| (rad/s)", score,
        {"omega": "closed form (scipy.special.ellipj)", "attitude": "DOP853 rtol 1e-13",
         "reference_omega_error": float(np.abs(ref.y[:3] - exact).max())})


def make_problems(names, model=None, long_t_end: float = 1e4, t_end: float = 100.0) -> list:
    """The problems by name (``"rotor"``, ``"rigid"``, ``"long"``); ``model``:
    the rotor's (a RotorModel, default the paper's); ``t_end`` the duration of
    the rotor and rigid-body problems."""
    out = []
    for name in names:
        if name not in LADDERS:
            raise ValueError(f"`problems`: unknown {name!r}; allowed: {', '.join(LADDERS)}")
        if name == "rigid":
            out.append(_rigid_problem(t_end))
            continue
        if model is None:
            from rotor_example.model import load_model

            model = load_model()
        m = getattr(model, "model", model)
        if name == "rotor":
            out.append(precision.model_problem(m, "rotor", t_end=t_end, dt=0.5, error="THETA",
                                               title=f"the paper's rotor spacecraft, "
                                                     f"{t_end:g} s"))
        else:
            out.append(precision.model_problem(m, "long", t_end=long_t_end, dt=10.0,
                                               reference=False, title=f"the paper's rotor "
                                               f"spacecraft, {long_t_end:g} s"))
    return out


def _parser():
    ap = argparse.ArgumentParser(
        prog="python -m rotor_example accuracy",
        description="Work-precision of the integrators: error vs time and vs RHS calls.")
    ap.add_argument("--problems", default="rotor,rigid,long",
                    help="comma-separated: rotor, rigid, long (default: all three)")
    ap.add_argument("--methods", default=None,
                    help="comma-separated subset of " + ", ".join(ALL_METHODS) + " (default "
                         "all; with --quick " + ", ".join(QUICK) + ")")
    ap.add_argument("--repeats", type=int, default=3,
                    help="runs per point; the median time is reported (default 3)")
    ap.add_argument("--max-repeat-seconds", type=float, default=2.0,
                    help="a point whose run takes longer is not repeated (default 2)")
    ap.add_argument("--quick", action="store_true",
                    help="a check in seconds: " + ", ".join(QUICK) + " at two settings each "
                         f"(others: two of their ladder), {QUICK_T_END:g} s runs, a "
                         f"{QUICK_LONG_T_END:g} s long run, one repeat")
    ap.add_argument("--long", action="store_true",
                    help="the long problem's full ladder (all methods; several minutes)")
    ap.add_argument("--long-t-end", type=float, default=None,
                    help=f"duration of the long problem (default 1e4 s; {QUICK_LONG_T_END:g} s "
                         "with --quick)")
    ap.add_argument("--json", metavar="PATH", help="write the results as JSON")
    ap.add_argument("--plot", metavar="DIR", help="write PNG plots (needs matplotlib)")
    ap.add_argument("--no-projection", action="store_true",
                    help="do not project the Euler parameters between steps (the output is "
                         "normalized)")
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
    chosen = args.methods or ",".join(QUICK if args.quick else ALL_METHODS)
    methods = [s for s in chosen.split(",") if s]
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
    long_t_end = args.long_t_end or (QUICK_LONG_T_END if args.quick else 1e4)

    def ladders(problem):
        table = LONG_FULL if (problem.name == "long" and args.long) else LADDERS[problem.name]
        if not args.quick or problem.name == "long":
            return {m: v for m, v in table.items() if m in methods}
        return {m: QUICK.get(m, v[1::2][:2]) for m, v in table.items() if m in methods}

    def progress(pt):
        if not args.quiet:
            print(f"  {pt.problem:6} {pt.method:8} {pt.setting:9.3g}  "
                  f"{1e3 * pt.seconds:9.1f} ms  {pt.error_text()}", file=sys.stderr)

    problems = make_problems(names, long_t_end=long_t_end,
                             t_end=QUICK_T_END if args.quick else 100.0)
    results = precision.report(problems, ladders,
                               repeats=1 if args.quick else args.repeats,
                               max_repeat_seconds=args.max_repeat_seconds, progress=progress,
                               project=not args.no_projection, plot=args.plot)
    results["options"] = vars(args)
    print(f"total {results['seconds']:.1f} s")
    if args.json:
        path = Path(args.json)
        write_atomic(path, json.dumps(results, indent=1) + "\n", parents=True)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(accuracy_main())

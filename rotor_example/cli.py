"""``python -m rotor_example``: derive, simulate, run (both), accuracy.

``derive`` and ``simulate`` (and ``run``) take ``--scene FILE.toml``
(:mod:`rotor_example.scene`): the scene's effects are derived and simulated,
with its parameters, initial state, integrator and outputs; ``--t-end``,
``--method``, ``--rtol``, ``--atol`` and ``--step`` given on the command line
override the scene's.  Without ``--scene`` the commands are the paper's case.
``accuracy`` hands its arguments to ``rotor_example.accuracy.accuracy_main``
(the numerics issue's work-precision report) when that module exists.

Every error is one line on stderr and exit status 2 (a scene's errors read
``FILE:LINE:COLUMN: message``); output files are written atomically (a failed
run never leaves a half-written file in place of a good one).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from formac import __version__
from rotor_example.integrate import METHODS

__all__ = ["main"]


class Progress:
    """A progress bar on stderr, shown once a run has lasted a second (and
    only on a terminal, or when ``FORMAC_PROGRESS=1``)."""

    def __init__(self, t_end: float, stream=None) -> None:
        self.t_end = t_end
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.shown = False
        self.enabled = os.environ.get("FORMAC_PROGRESS") == "1" or (
            hasattr(self.stream, "isatty") and self.stream.isatty())
        self._last = 0.0

    def __call__(self, t: float) -> None:
        now = time.perf_counter()
        if not self.enabled or now - self.start < 1.0 or now - self._last < 0.1:
            return
        self._last = now
        frac = min(max(t / self.t_end, 0.0), 1.0)
        n = int(frac * 30)
        self.stream.write(f"\r[{'#' * n}{'.' * (30 - n)}] {100 * frac:5.1f}%  t = {t:8.2f} s")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


def _atomic_write(path: str, data: str | bytes) -> None:
    from rotor_example.derivation import write_atomic

    write_atomic(Path(path), data)


DEFAULTS = {"t_end": 100.0, "method": "DOP853", "rtol": 1e-10, "atol": 1e-12}


def _load(args, effects=()):
    from rotor_example.model import load_model

    return load_model(effects=effects, use_cache=not args.no_cache, verbose=False)


def _scene(args):
    from rotor_example.scene import load_scene

    return load_scene(args.scene) if getattr(args, "scene", None) else None


def cmd_derive(args) -> int:
    from rotor_example import effects as fx
    from rotor_example.model import derive, write_products

    scene = _scene(args)
    out = Path(args.output)
    if scene is None:
        d = derive()
        summary = write_products(d, out)
    else:
        names = scene.effect_names
        d = derive(fx.program(names), source=f"{scene.name or 'scene'}.formac")
        summary = write_products(d, out, names, fx.speeds(names))
        print(f"scene {scene.name or scene.source}: effects "
              f"{', '.join(names) or 'none (the base program)'}")
    x_terms = sum(v for k, v in summary["terms"].items() if k.startswith("X("))
    y_terms = sum(v for k, v in summary["terms"].items() if k.startswith("Y("))
    print(f"derived {summary['entries']['X']} X(J,K), {summary['entries']['Y']} Y(J), "
          f"K and H(1..3) in {d.seconds:.3f} s")
    print(f"terms: X {x_terms}, Y {y_terms}")
    for name, ops in summary["operations"].items():
        print(f"operations ({name}, with CSE): {ops['adds']} adds/subtracts, {ops['mults']} "
              f"multiplies, {ops['divs']} divides, {ops['calls']} calls")
    files = ["rotor.f", "rotor_xy.py", "rotor_invariants.py"]
    files += ["rotor_power.py"] if "power" in summary["operations"] else []
    files += ["outputs.txt", "program.formac", "summary.json"]
    print("wrote " + ", ".join(str(out / f) for f in files))
    return 0


def _opt(args, name):
    v = getattr(args, name)
    return DEFAULTS[name] if v is None else v


def _simulate(args, model, params, **extra):
    t_end = _opt(args, "t_end")
    dt = 0.1 if t_end <= 1000 else t_end / 10000
    t_eval = np.linspace(0.0, t_end, round(t_end / dt) + 1)
    prog = Progress(t_end)
    try:
        res = model.simulate(params, t_end=t_end, method=_opt(args, "method"),
                             rtol=_opt(args, "rtol"), atol=_opt(args, "atol"), t_eval=t_eval,
                             step=args.step, progress=prog, **extra)
    finally:
        prog.close()
    return res


def _simulate_scene(args, scene, model):
    over = {k: getattr(args, k) for k in ("t_end", "method", "rtol", "atol", "step")
            if getattr(args, k) is not None}
    if over.get("method", scene.integrator["method"]) != "RK4":
        over.setdefault("step", None)
    prog = Progress(over.get("t_end", scene.t_end))
    try:
        return scene.run(model, progress=prog, **over)
    finally:
        prog.close()


def _drift(name, unit, v, out) -> None:
    v0 = v[0]
    d = float(np.max(np.abs(v - v0)))
    rel = f"{d / abs(v0):.2e}" if v0 else "inf"
    print(f"{name}(0) = {v0:.4f} {unit:9s}largest drift {d:.3e} ({rel} relative)", file=out)


def report(res, out=None) -> None:
    """K, H at t = 0 and their largest change, the work of each effect, the
    condition number of X, and theta every 10 s (those that were computed);
    to ``out`` (default: standard output)."""
    out = sys.stdout if out is None else out
    if not res.success:
        print(f"integration stopped: {res.message} (status {res.status})", file=out)
        if len(res.t) == 0:
            return
    print(f"method {res.method}: {res.nfev} right-hand sides, {res.seconds:.3f} s", file=out)
    if len(res.K):
        _drift("K", "N-m", res.K, out)
    if len(res.H):
        _drift("H", "kg-m^2/s", res.H, out)
    if res.work and len(res.K):
        print(f"K at the end = {res.K[-1]:.4f} N-m; K(end) - K(0) = {res.K[-1] - res.K[0]:.6g}"
              f" N-m, total work {sum(w[-1] for w in res.work.values()):.6g} N-m", file=out)
    for name, w in res.work.items():
        print(f"work done by {name}: {w[-1]:.6g} N-m", file=out)
    if "cond" in res.outputs and len(res.cond):
        print(f"condition number of X: {res.cond.min():.3g} .. {res.cond.max():.3g}", file=out)
    if len(res.quat):
        qn = np.abs(np.linalg.norm(res.quat, axis=0) - 1).max()
        print(f"Euler parameters: largest | |eps| - 1 | = {qn:.2e}", file=out)
    if ("u" in res.outputs and "theta" not in res.outputs) or not len(res.theta):
        u = res.u[:, -1]
        print("u at the end: " + ", ".join(f"{x:.6g}" for x in u), file=out)
    if not len(res.theta):
        return
    print("   t (s)   theta (deg)", file=out)
    step = 10.0 if res.t[-1] <= 200 else 10.0 ** math.floor(math.log10(res.t[-1] / 10))
    for tt in np.arange(0.0, res.t[-1] + 1e-9, step):
        i = int(np.argmin(np.abs(res.t - tt)))
        print(f"{res.t[i]:8.1f}   {math.degrees(res.theta[i]):10.4f}", file=out)


def _every_second(res) -> np.ndarray:
    idx = [int(np.argmin(np.abs(res.t - s))) for s in np.arange(0.0, res.t[-1] + 1e-9, 1.0)]
    return np.array(idx, dtype=int)


def _columns(res, i) -> list:
    """``(json key, csv headers, values (n, k))`` of the computed outputs."""
    have = res.outputs
    cols = []

    def add(key, heads, values):
        cols.append((key, heads, np.asarray(values, dtype=float).reshape(len(i), -1)))

    for key, name, heads, values in (
            ("theta", "theta", ["theta"], res.theta),
            ("K", "K", ["K"], res.K),
            ("H", "H", ["H"], res.H),
            ("q", "q", ["q"], res.q),
            ("u", "u", [f"u{j}" for j in range(1, 8)], res.u.T),
            ("quat", "quaternion", ["eps1", "eps2", "eps3", "eps4"], res.quat.T),
            ("x", "x", ["x1", "x2", "x3"], res.x.T)):
        if name in have and len(values):
            add(key, heads, np.asarray(values)[i])
    for name, w in res.work.items():
        add(f"work_{name}", [f"work_{name}"], w[i])
    if "cond" in have and len(res.cond) == len(res.t):
        add("cond", ["cond"], res.cond[i])
    return cols


def write_json(res, path: str) -> None:
    i = _every_second(res)
    data = {"t": res.t[i].tolist()}
    for key, heads, values in _columns(res, i):
        if key == "x" and res.outputs == _legacy():
            continue  # the paper's file: as before
        data[key] = values[:, 0].tolist() if len(heads) == 1 else values.tolist()
    data.update(status=res.status, message=res.message)
    _atomic_write(path, json.dumps(data) + "\n")


def _legacy():
    from rotor_example.model import LEGACY_OUTPUTS

    return LEGACY_OUTPUTS


def write_csv(res, path: str) -> None:
    i = _every_second(res)
    cols = _columns(res, i)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t", *(h for _, heads, _ in cols for h in heads)])
    for row, k in enumerate(i):
        vals = [res.t[k], *(v for _, _, values in cols for v in values[row])]
        w.writerow([f"{v:.12g}" for v in vals])
    _atomic_write(path, buf.getvalue())


def write_plot(res, path: str, title: str = "Simulation results (Fig. 2)") -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise SystemExit(
            "error: --plot needs matplotlib: python -m pip install -e '.[plot]'") from None
    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=120)
    ax.plot(res.t, np.degrees(res.theta), lw=1.2, color="k")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$\theta$ (deg)")
    ax.set_xlim(res.t[0], res.t[-1])
    ax.set_ylim(bottom=0)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    _atomic_write(path, buf.getvalue())


def _outputs(args, res) -> None:
    if args.json:
        write_json(res, args.json)
    if args.csv:
        write_csv(res, args.csv)
    if args.plot:
        if not len(res.theta):
            raise ValueError("--plot needs the theta output (add \"theta\" to [outputs] "
                             "quantities)")
        write_plot(res, args.plot)
        print(f"wrote {args.plot}")


def _params_and_model(args):
    from rotor_example.params import PAPER_PARAMS

    return _load(args), dict(PAPER_PARAMS)


def cmd_simulate(args) -> int:
    scene = _scene(args)
    if scene is not None:
        return _scene_run(args, scene, scene.model(use_cache=not args.no_cache))
    model, params = _params_and_model(args)
    res = _simulate(args, model, params)
    report(res)
    if len(res.t):
        _outputs(args, res)
    return 0 if res.success else 1


def _scene_run(args, scene, model) -> int:
    print(f"scene {scene.name or scene.source}: effects "
          f"{', '.join(scene.effect_names) or 'none'}")
    res = _simulate_scene(args, scene, model)
    report(res)
    if len(res.t):
        _outputs(args, res)
    return 0 if res.success else 1


def cmd_run(args) -> int:
    from rotor_example.model import cache_dir

    t0 = time.perf_counter()
    scene = _scene(args)
    if scene is not None:
        model = scene.model(use_cache=not args.no_cache)
    else:
        model, params = _params_and_model(args)
    print(f"model ready in {time.perf_counter() - t0:.3f} s "
          f"(derivation {model.summary['derive_seconds']:.3f} s, cache {cache_dir()})")
    if scene is not None:
        return _scene_run(args, scene, model)
    return cmd_simulate_with(args, model, params)


def cmd_accuracy(args) -> int:
    """The numerics issue's report, if its module is there."""
    try:
        from rotor_example.accuracy import accuracy_main
    except ImportError as e:
        if e.name not in ("rotor_example.accuracy", None):
            raise
        raise ValueError("the accuracy command is not available (rotor_example/accuracy.py "
                         "with accuracy_main(argv) is not installed)") from None
    return int(accuracy_main(list(args.rest)) or 0)


def cmd_simulate_with(args, model, params) -> int:
    res = _simulate(args, model, params)
    report(res)
    if len(res.t):
        _outputs(args, res)
    return 0 if res.success else 1


def _scene_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", metavar="FILE.toml",
                   help="a scene file (rotor_example/scenes/*.toml; a bare name such as "
                        "paper.toml is also looked up there)")


def _common(p: argparse.ArgumentParser) -> None:
    _scene_option(p)
    p.add_argument("--t-end", type=float, default=None,
                   help="end time in s (default 100, or the scene's)")
    p.add_argument("--method", default=None, choices=METHODS,
                   help="integrator (default DOP853, or the scene's)")
    p.add_argument("--rtol", type=float, default=None, help="default 1e-10, or the scene's")
    p.add_argument("--atol", type=float, default=None, help="default 1e-12, or the scene's")
    p.add_argument("--step", type=float, default=None, help="step of the fixed-step RK4")
    p.add_argument("--json", metavar="PATH", help="write t, theta, K, H, q, u, quat every second")
    p.add_argument("--csv", metavar="PATH", help="write the same as CSV")
    p.add_argument("--plot", metavar="PATH", help="write the theta(t) plot (PNG; needs matplotlib)")
    p.add_argument("--no-cache", action="store_true", help="derive again, do not use the cache")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m rotor_example",
                                 description="The rotor spacecraft of Levinson (1977).")
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    ap.add_argument("--version", action="version", version=f"rotor_example {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("derive", help="derive X, Y, K, H and write the deck and numpy code")
    d.add_argument("-o", "--output", default="rotor_out", help="folder (default rotor_out)")
    _scene_option(d)
    d.set_defaults(func=cmd_derive)
    s = sub.add_parser("simulate", help="simulate the paper's case, or a scene")
    _common(s)
    s.set_defaults(func=cmd_simulate)
    r = sub.add_parser("run", help="derive (or use the cache) and simulate: the paper's check")
    _common(r)
    r.set_defaults(func=cmd_run)
    a = sub.add_parser("accuracy", help="accuracy versus cost (the numerics issue's report; "
                       "its options are its own)", add_help=False)
    a.set_defaults(func=cmd_accuracy, rest=())
    return ap


def main(argv=None) -> int:
    from rotor_example.scene import SceneError

    ap = build_parser()
    args, rest = ap.parse_known_args(argv)
    if args.command == "accuracy":
        args.rest = rest
    elif rest:
        ap.error(f"unrecognized arguments: {' '.join(rest)}")
    try:
        return args.func(args)
    except SystemExit:
        raise
    except SceneError as e:
        if args.debug:
            raise
        print(str(e), file=sys.stderr)
        return 2
    except (ValueError, OSError) as e:
        if args.debug:
            raise
        print(f"error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # formac errors carry FILE:LINE:COLUMN already
        from formac.errors import FormacError

        if args.debug or not isinstance(e, FormacError):
            raise
        print(str(e), file=sys.stderr)
        return 2

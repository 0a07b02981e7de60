"""``python -m rotor_example``: derive, simulate, run (both), accuracy.

Every error is one line on stderr and exit status 2; output files are written
atomically (a failed run never leaves a half-written file in place of a good
one).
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
    from rotor_example.model import _write

    if isinstance(data, bytes):
        p = Path(path)
        tmp = p.with_name(p.name + ".tmp")
        tmp.write_bytes(data)
        os.replace(tmp, p)
    else:
        _write(Path(path), data)


def _load(args, effects=()):
    from rotor_example.model import load_model

    return load_model(effects=effects, use_cache=not args.no_cache, verbose=False)


def cmd_derive(args) -> int:
    from rotor_example.model import derive, write_products

    d = derive()
    out = Path(args.output)
    summary = write_products(d, out)
    x_terms = sum(v for k, v in summary["terms"].items() if k.startswith("X("))
    y_terms = sum(v for k, v in summary["terms"].items() if k.startswith("Y("))
    print(f"derived {summary['entries']['X']} X(J,K), {summary['entries']['Y']} Y(J), "
          f"K and H(1..3) in {d.seconds:.3f} s")
    print(f"terms: X {x_terms}, Y {y_terms}")
    for name, ops in summary["operations"].items():
        print(f"operations ({name}, with CSE): {ops['adds']} adds/subtracts, {ops['mults']} "
              f"multiplies, {ops['divs']} divides, {ops['calls']} calls")
    print(f"wrote {out / 'rotor.f'}, {out / 'rotor_xy.py'}, {out / 'rotor_invariants.py'}, "
          f"{out / 'outputs.txt'}, {out / 'summary.json'}")
    return 0


def _simulate(args, model, params, **extra):
    t_end = args.t_end
    dt = 0.1 if t_end <= 1000 else t_end / 10000
    t_eval = np.linspace(0.0, t_end, round(t_end / dt) + 1)
    prog = Progress(t_end)
    try:
        res = model.simulate(params, t_end=t_end, method=args.method, rtol=args.rtol,
                             atol=args.atol, t_eval=t_eval, step=args.step, progress=prog,
                             **extra)
    finally:
        prog.close()
    return res


def report(res, out=sys.stdout) -> None:
    """K, H at t = 0, their drift, and theta every 10 s."""
    if not res.success:
        print(f"integration stopped: {res.message} (status {res.status})", file=out)
        if len(res.t) == 0:
            return
    K0, H0 = res.K[0], res.H[0]
    dK = float(np.max(np.abs(res.K - K0)))
    dH = float(np.max(np.abs(res.H - H0)))
    print(f"method {res.method}: {res.nfev} right-hand sides, {res.seconds:.3f} s", file=out)
    print(f"K(0) = {K0:.4f} N-m      largest drift {dK:.3e} ({dK / abs(K0):.2e} relative)",
          file=out)
    print(f"H(0) = {H0:.4f} kg-m^2/s largest drift {dH:.3e} ({dH / abs(H0):.2e} relative)",
          file=out)
    qn = np.abs(np.linalg.norm(res.quat, axis=0) - 1).max()
    print(f"Euler parameters: largest | |eps| - 1 | = {qn:.2e}", file=out)
    print("   t (s)   theta (deg)", file=out)
    step = 10.0
    for tt in np.arange(0.0, res.t[-1] + 1e-9, step):
        i = int(np.argmin(np.abs(res.t - tt)))
        print(f"{res.t[i]:8.1f}   {math.degrees(res.theta[i]):10.4f}", file=out)


def _every_second(res) -> np.ndarray:
    idx = [int(np.argmin(np.abs(res.t - s))) for s in np.arange(0.0, res.t[-1] + 1e-9, 1.0)]
    return np.array(idx, dtype=int)


def write_json(res, path: str) -> None:
    i = _every_second(res)
    data = {"t": res.t[i].tolist(), "theta": res.theta[i].tolist(), "K": res.K[i].tolist(),
            "H": res.H[i].tolist(), "q": res.q[i].tolist(), "u": res.u[:, i].T.tolist(),
            "quat": res.quat[:, i].T.tolist(), "status": res.status, "message": res.message}
    _atomic_write(path, json.dumps(data) + "\n")


def write_csv(res, path: str) -> None:
    i = _every_second(res)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t", "theta", "K", "H", "q", *(f"u{j}" for j in range(1, 8)),
                "eps1", "eps2", "eps3", "eps4", "x1", "x2", "x3"])
    for k in i:
        w.writerow([f"{v:.12g}" for v in (res.t[k], res.theta[k], res.K[k], res.H[k], res.q[k],
                                          *res.u[:, k], *res.quat[:, k], *res.x[:, k])])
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
        write_plot(res, args.plot)
        print(f"wrote {args.plot}")


def _params_and_model(args):
    from rotor_example.params import PAPER_PARAMS

    return _load(args), dict(PAPER_PARAMS)


def cmd_simulate(args) -> int:
    model, params = _params_and_model(args)
    res = _simulate(args, model, params)
    report(res)
    if len(res.t):
        _outputs(args, res)
    return 0 if res.success else 1


def cmd_run(args) -> int:
    from rotor_example.model import cache_dir

    t0 = time.perf_counter()
    model, params = _params_and_model(args)
    print(f"model ready in {time.perf_counter() - t0:.3f} s "
          f"(derivation {model.summary['derive_seconds']:.3f} s, cache {cache_dir()})")
    return cmd_simulate_with(args, model, params)


def cmd_simulate_with(args, model, params) -> int:
    res = _simulate(args, model, params)
    report(res)
    if len(res.t):
        _outputs(args, res)
    return 0 if res.success else 1


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--t-end", type=float, default=100.0, help="end time in s (default 100)")
    p.add_argument("--method", default="DOP853", choices=METHODS)
    p.add_argument("--rtol", type=float, default=1e-10)
    p.add_argument("--atol", type=float, default=1e-12)
    p.add_argument("--step", type=float, default=None, help="step of the fixed-step RK4")
    p.add_argument("--json", metavar="PATH", help="write t, theta, K, H, q, u, quat every second")
    p.add_argument("--csv", metavar="PATH", help="write the same as CSV")
    p.add_argument("--plot", metavar="PATH", help="write the theta(t) plot (PNG; needs matplotlib)")
    p.add_argument("--no-cache", action="store_true", help="derive again, do not use the cache")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m rotor_example",
                                 description="The rotor spacecraft of Levinson (1977).")
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("derive", help="derive X, Y, K, H and write the deck and numpy code")
    d.add_argument("-o", "--output", default="rotor_out", help="folder (default rotor_out)")
    d.set_defaults(func=cmd_derive)
    s = sub.add_parser("simulate", help="simulate the paper's case")
    _common(s)
    s.set_defaults(func=cmd_simulate)
    r = sub.add_parser("run", help="derive (or use the cache) and simulate: the paper's check")
    _common(r)
    r.set_defaults(func=cmd_run)
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except SystemExit:
        raise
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

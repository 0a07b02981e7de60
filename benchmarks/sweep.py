"""Monte-Carlo sweeps of the paper's 100 s case: the batched integrator against the loop.

The paper's rotor (tests/numeric/paper_rotor.py), DOP853 at rtol 1e-8 (atol
1e-12) to t = 100 s, outputs every 1 s, dispersed over its masses, inertias
and initial rates (:data:`VARY`, :data:`VARY_INITIAL`); collected per
trajectory: theta at the end, its maximum and minimum, the drift of K and |H|.
In the same run:

* the loop of one-at-a-time ``Model.simulate`` runs of the same samples,
  timed on ``--loop`` samples (default 100) and scaled;
* the batched integrator (``Model.sweep``) on 1, 2 and 4 local worker
  processes for 10^2, 10^3 and 10^4 samples, each configuration in a fresh
  process (so that its peak memory is its own);
* the batched evaluator alone (``model.py``'s ``rhs`` on a chunk of states),
  whose cost per state the whole integration's cost per right-hand side per
  state is compared with: measured in each configuration's process, at its
  chunk, just before and just after the sweep (the mean of the two medians).

Columns: wall seconds, seconds per trajectory, the speed-up over the loop,
right-hand sides per trajectory, time per right-hand side per state (wall
time x the cores used / all right-hand sides), its ratio to the evaluator's
own cost per state, and the peak resident memory of the parent and of the
largest worker.  The per-trajectory tables of one configuration size are
compared byte for byte across the worker counts.  Targets: 10^4 trajectories
in at most 60 s on 2 cores (>= 25x the loop); time per right-hand side per
state within 3x of the evaluator's.  The machine is shared: the load average
is recorded before and after, and ratios taken within the run.

Prints a table and writes benchmarks/results/sweep.json.  Run:
``python benchmarks/sweep.py [--sizes 100,1000,10000] [--workers 1,2,4] [--loop 100]``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

from formac.numeric.files import write_atomic  # noqa: E402
from formac.numeric.model import Model  # noqa: E402

VARY = {
    "MB": {"distribution": "normal", "std": 10.0, "min": 450.0},
    "MR": {"distribution": "uniform", "low": 9.0, "high": 11.0},
    "BETA": {"distribution": "normal", "std": 2.0},
    "RHO": {"distribution": "uniform", "low": [48.0, 43.0, 9.0], "high": [52.0, 47.0, 11.0]},
}
VARY_INITIAL = {f"U({j})": {"distribution": "normal", "mean": 0.0, "std": 0.02}
                for j in (1, 2, 3)}
COLLECT = {"final": ["THETA"], "max": ["THETA"], "min": ["THETA"], "drift": ["KE", "HABS"]}
OPTIONS = {"t_end": 100.0, "method": "DOP853", "rtol": 1e-8, "atol": 1e-12}
SEED = 1977


def _model(folder: Path) -> Model:
    return Model.load(folder)


def paper_rotor_folder(where: Path) -> Path:
    """The paper's rotor derived into the model folder ``where`` (the model the
    numeric tests use)."""
    from tests.numeric.paper_rotor import paper_rotor

    return paper_rotor(where).folder


def _sweep(model, n, workers, chunk):
    return model.sweep(n, seed=SEED, vary=VARY, vary_initial=VARY_INITIAL, collect=COLLECT,
                       workers=workers, chunk=chunk, **OPTIONS)


def _cpu() -> float:
    """CPU seconds of this process and of its finished children (the workers)."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def one(folder: Path, n: int, workers: int, chunk: int | None) -> dict:
    """One configuration, in this (fresh) process."""
    model = _model(folder)
    size = _chunk(n, workers, chunk)
    before = evaluator(model, size)
    c0, t0 = _cpu(), time.perf_counter()
    r = _sweep(model, n, workers, chunk)
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    after = evaluator(model, size)
    ev = {k: (before[k] + after[k]) / 2 for k in ("us_per_state", "cpu_us_per_state")}
    return {"samples": n, "workers": workers, "chunk": size, "evaluator": ev,
            "seconds": wall, "cpu_seconds": cpu,
            "nfev": int(r["nfev"].sum()), "failed": int((~r.success).sum()),
            "table_sha256": hashlib.sha256(r.csv_text().encode()).hexdigest(),
            "maxrss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "children_maxrss_mib": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024}


def loop(model, n: int) -> dict:
    """The one-at-a-time runs of the first ``n`` samples (the same draws)."""
    r = _sweep(model, n, 1, n)  # only for its drawn values
    params = [k for k in r.varied if k in model.parameters]
    initial = [k for k in r.varied if k not in model.parameters]
    model.simulate(t_end=1.0)  # warm
    c0, t0 = time.process_time(), time.perf_counter()
    nfev = 0
    theta = []
    for i in range(n):
        s = model.simulate({k: r[k][i] for k in params},
                           initial={k: r[k][i] for k in initial}, **OPTIONS)
        nfev += s.nfev
        theta.append(s.THETA[-1])
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    dtheta = float(np.abs(np.array(theta) - r["THETA.final"]).max())
    return {"samples": n, "seconds": wall, "seconds_per_trajectory": wall / n,
            "cpu_seconds_per_trajectory": cpu / n, "nfev": nfev,
            "theta_final_max_difference_rad": dtheta}


def _chunk(n: int, workers: int, chunk: int | None) -> int:
    """The trajectories integrated together (the sweep's own choice without ``chunk``)."""
    from formac.numeric.sweep import _bounds

    a, b = _bounds(n, chunk, workers)[0]
    return b - a


def evaluator(model, chunk: int, rounds: int = 5) -> dict:
    """model.py's ``rhs`` alone on ``chunk`` states (varied parameters as arrays):
    the median over ``rounds`` of wall and CPU seconds per state."""
    rng = np.random.default_rng(0)
    y = model.state()[:, None] + rng.normal(scale=0.05, size=(len(model.state()), chunk))
    p = list(model.params().tolist())
    for k, label in enumerate(model.parameters):
        if label.split("(")[0] in VARY:
            p[k] = np.full(chunk, p[k]) * (1 + 0.01 * rng.normal(size=chunk))
    t = np.zeros(chunk)
    model.code.batch_rhs(t, y, p)
    calls = max(5, 20000 // chunk)
    walls, cpus = [], []
    for _ in range(rounds):
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(calls):
            model.code.batch_rhs(t, y, p)
        walls.append((time.perf_counter() - t0) / calls / chunk)
        cpus.append((time.process_time() - c0) / calls / chunk)
    return {"chunk": chunk, "us_per_state": statistics.median(walls) * 1e6,
            "cpu_us_per_state": statistics.median(cpus) * 1e6}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="100,1000,10000")
    ap.add_argument("--workers", default="1,2,4")
    ap.add_argument("--loop", type=int, default=100, help="one-at-a-time runs timed")
    ap.add_argument("--chunk", type=int, default=None,
                    help="trajectories per chunk (default: the sweep's own choice)")
    ap.add_argument("--one", nargs=4, metavar=("FOLDER", "N", "WORKERS", "CHUNK"),
                    help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        folder, n, w, c = args.one
        print(json.dumps(one(Path(folder), int(n), int(w), None if c == "auto" else int(c))))
        return 0
    os.environ.setdefault("FORMAC_CACHE", tempfile.mkdtemp(prefix="formac-bench-"))
    folder = paper_rotor_folder(Path(tempfile.mkdtemp(prefix="formac-rotor-")))
    model = _model(folder)
    load_before = os.getloadavg()
    cores = os.cpu_count() or 1
    sizes = [int(s) for s in args.sizes.split(",")]
    counts = [int(s) for s in args.workers.split(",")]
    lp = loop(model, args.loop)
    rows = []
    for n in sizes:
        for w in counts:
            proc = subprocess.run([sys.executable, __file__, "--one", str(folder), str(n), str(w),
                                   str(args.chunk or "auto")], capture_output=True, text=True,
                                  check=True, env={**os.environ, "PYTHONPATH": str(REPO)})
            row = json.loads(proc.stdout.splitlines()[-1])
            used = min(w, cores)
            e = row["evaluator"]
            row["seconds_per_trajectory"] = row["seconds"] / n
            row["speedup_over_loop"] = lp["seconds_per_trajectory"] / row["seconds_per_trajectory"]
            row["cpu_speedup_over_loop"] = (lp["cpu_seconds_per_trajectory"] * n
                                            / row["cpu_seconds"])
            row["rhs_per_trajectory"] = row["nfev"] / n
            row["us_per_rhs_per_state"] = row["seconds"] * used / row["nfev"] * 1e6
            row["ratio_to_evaluator"] = row["us_per_rhs_per_state"] / e["us_per_state"]
            row["cpu_us_per_rhs_per_state"] = row["cpu_seconds"] / row["nfev"] * 1e6
            row["cpu_ratio_to_evaluator"] = (row["cpu_us_per_rhs_per_state"]
                                             / e["cpu_us_per_state"])
            rows.append(row)
            print(f"  {n:>6} samples, {w} worker(s): {row['seconds']:8.2f} s", flush=True)
    load_after = os.getloadavg()
    same = {}
    for row in rows:
        same.setdefault(row["samples"], set()).add(row["table_sha256"])
    identical = {n: len(h) == 1 for n, h in same.items()}
    print()
    print("the paper's 100 s case, DOP853 rtol 1e-8, dispersed (benchmarks/sweep.py)")
    print(f"loop of Model.simulate: {lp['seconds_per_trajectory']:.3f} s per trajectory "
          f"({lp['cpu_seconds_per_trajectory']:.3f} s CPU; {lp['samples']} timed), "
          f"{lp['nfev'] / lp['samples']:.0f} RHS per trajectory")
    print("x loop: wall time per trajectory of the loop / of the sweep; CPU x: the same in CPU "
          "seconds; us/RHS/st: wall seconds x cores used / right-hand sides; CPU us: CPU "
          "seconds / right-hand sides; eval: the evaluator's (wall, CPU) us per state at the "
          "chunk")
    print(f"{'samples':>8} {'workers':>7} {'chunk':>6} {'seconds':>9} {'CPU s':>8} "
          f"{'s/traj':>9} {'x loop':>7} {'CPU x':>6} {'RHS/traj':>8} {'us/RHS/st':>9} "
          f"{'x eval':>6} {'CPU us':>7} {'x eval':>6} {'eval':>13} {'RSS MiB':>7} {'worker':>6}")
    for r in rows:
        print(f"{r['samples']:>8} {r['workers']:>7} {r['chunk']:>6} {r['seconds']:>9.2f} "
              f"{r['cpu_seconds']:>8.2f} {r['seconds_per_trajectory']:>9.4f} "
              f"{r['speedup_over_loop']:>7.1f} {r['cpu_speedup_over_loop']:>6.1f} "
              f"{r['rhs_per_trajectory']:>8.0f} "
              f"{r['us_per_rhs_per_state']:>9.3f} {r['ratio_to_evaluator']:>6.2f} "
              f"{r['cpu_us_per_rhs_per_state']:>7.3f} {r['cpu_ratio_to_evaluator']:>6.2f} "
              f"{r['evaluator']['us_per_state']:>6.3f},{r['evaluator']['cpu_us_per_state']:>6.3f} "
              f"{r['maxrss_mib']:>7.0f} {r['children_maxrss_mib']:>6.0f}")
    print(f"tables identical across worker counts: {identical}")
    print(f"theta at 100 s, batched against the loop: max difference "
          f"{lp['theta_final_max_difference_rad']:.2e} rad")
    print(f"load average before {load_before}, after {load_after} ({cores} cores)")
    out = {"options": OPTIONS, "vary": VARY, "vary_initial": VARY_INITIAL, "seed": SEED,
           "chunk": args.chunk, "loop": lp,
           "runs": rows,
           "tables_identical_across_workers": {str(k): v for k, v in identical.items()},
           "loadavg_before": load_before, "loadavg_after": load_after, "cores": cores}
    path = HERE / "results" / "sweep.json"
    write_atomic(path, json.dumps(out, indent=2) + "\n", parents=True)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

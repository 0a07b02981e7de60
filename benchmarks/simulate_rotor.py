"""Simulation cost of the paper's rotor spacecraft (issue: rotor_example).

Prints a table and writes benchmarks/results/simulate_rotor.json:

* the per-call time of the full right-hand side (generated X and Y, the
  Cholesky solve of X u' = Y, Euler-parameter and position kinematics);
* wall time (median of repeats), right-hand-side count and K/H drift of the
  paper's 100 s run with DOP853 at rtol 1e-6, 1e-8, 1e-10, 1e-12
  (atol = rtol / 100);
* theta every 10 s of the rtol 1e-10 run.

Targets: one RHS <= 20 µs; the 100 s run at rtol 1e-10 <= 0.25 s.
Run: ``python benchmarks/simulate_rotor.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rotor_example import PAPER_PARAMS, load_model


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    model = load_model()
    f = model.rhs_function(PAPER_PARAMS)
    y = model.initial_state(0.3, [0.1, 0.2, 0.3, 1.0, 0.5, 0.6, 0.7], [0, 0, 0, 1], [0, 0, 0])
    n = 5000
    rhs_us = min(timeit.repeat(lambda: f(0.0, y), number=n, repeat=7)) / n * 1e6
    rows = []
    for rtol in (1e-6, 1e-8, 1e-10, 1e-12):
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            r = model.simulate(PAPER_PARAMS, t_end=100.0, rtol=rtol, atol=rtol / 100)
            times.append(time.perf_counter() - t0)
        rows.append({
            "rtol": rtol, "seconds_median": statistics.median(times), "seconds_min": min(times),
            "nfev": int(r.nfev), "status": int(r.status),
            "K_drift_rel": float(np.abs(r.K / r.K[0] - 1).max()),
            "H_drift_rel": float(np.abs(r.H / r.H[0] - 1).max()),
        })
    r = model.simulate(PAPER_PARAMS, t_end=100.0, rtol=1e-10, atol=1e-12,
                       t_eval=np.arange(0.0, 100.01, 10.0))
    theta = [(float(t), math.degrees(th)) for t, th in zip(r.t, r.theta, strict=True)]
    print(f"one right-hand side: {rhs_us:.2f} µs (target <= 20)")
    print(f"K(0) = {r.K[0]:.4f} N-m, H(0) = {r.H[0]:.4f} kg-m^2/s")
    print(f"{'rtol':>8} {'median s':>9} {'min s':>7} {'nfev':>7} {'K drift':>9} {'H drift':>9}")
    for row in rows:
        print(f"{row['rtol']:8.0e} {row['seconds_median']:9.3f} {row['seconds_min']:7.3f} "
              f"{row['nfev']:7d} {row['K_drift_rel']:9.1e} {row['H_drift_rel']:9.1e}")
    print("target: the rtol 1e-10 run <= 0.25 s")
    print("   t (s)  theta (deg)")
    for t, th in theta:
        print(f"{t:8.1f}  {th:10.4f}")
    out = {"rhs_us": rhs_us, "runs": rows, "theta_deg": theta,
           "K0": float(r.K[0]), "H0": float(r.H[0])}
    path = Path(__file__).resolve().parent / "results" / "simulate_rotor.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

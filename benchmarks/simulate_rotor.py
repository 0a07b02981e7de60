"""Simulation cost of the paper's rotor: the general path against rotor_example
before it, measured in the same run.

*before* is rotor_example of commit 02c0d88 (its own evaluator, kinematics in
Python and simulate drivers), exported with ``git archive`` into a temporary
folder (or ``--baseline PATH``, a checkout of it); *after* is this checkout:
``rotor_example/rotor.formac`` derived and simulated by ``formac.numeric``
(``formac.load_model``).  Each side runs in its own Python process, the
rounds interleaved (before, after, before, ...), and the medians are reported:

* one right-hand side on one state (the minimum of 5 x 5000 calls per
  round), and with valgrind, the instructions per call (which do not wander
  with the machine's load);
* the paper's 100 s run at rtol 1e-10, atol 1e-12: both with theta, K and H
  every second ("same outputs"), and each with its own default outputs
  (before: every step; after: every output and integral every second);
  with valgrind, the instructions of the same-outputs run;
* the right-hand sides of each run, and theta every 10 s of both (they must
  agree to 1e-9 rad);
* the operation counts of the generated right-hand side (with CSE).

Targets: one RHS no slower than before (~12 us), the 100 s run no slower
than before (~0.19 s).  Prints a table and writes
``benchmarks/results/simulate_rotor.json``.
Run: ``python benchmarks/simulate_rotor.py [--rounds N] [--no-valgrind]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(HERE))

from instructions import instructions  # noqa: E402

from formac.numeric.files import write_atomic  # noqa: E402

BASELINE = "02c0d88"
STATE = "0.3, [0.1, 0.2, 0.3, 1.0, 0.5, 0.6, 0.7]"

#: Per side: how to load the model, one state's right-hand side, and the two runs.
SIDES = {
    "before": """
from rotor_example import PAPER_PARAMS, load_model
m = load_model()
f = m.rhs_function(PAPER_PARAMS)
q, u = {state}
y = m.initial_state(q, u, [0, 0, 0, 1], [0, 0, 0])
def same():
    return m.simulate(PAPER_PARAMS, t_end=100.0, rtol=1e-10, atol=1e-12,
                      t_eval=np.arange(0.0, 100.5, 1.0))
def default():
    return m.simulate(PAPER_PARAMS, t_end=100.0, rtol=1e-10, atol=1e-12)
def theta(r):
    return r.theta
""",
    "after": """
import formac
m = formac.load_model(os.path.join(ROOT, "rotor_example", "rotor.formac"))
f = m.rhs()
q, u = {state}
y = m.state({{"Q": q, "U": u}})
def same():
    return m.simulate(t_end=100.0, rtol=1e-10, atol=1e-12, output_step=1.0,
                      outputs=["THETA", "KE", "H", "HABS"])
def default():
    return m.simulate(t_end=100.0, rtol=1e-10, atol=1e-12)
def theta(r):
    return r.THETA
""",
}

_TIMING = """
import json, os, sys, time, timeit
import numpy as np
ROOT = sys.argv[1]
sys.path.insert(0, ROOT)
{side}
rhs_us = min(timeit.repeat(lambda: f(0.0, y), number=5000, repeat=5)) / 5000 * 1e6
out = {{"rhs_us": rhs_us}}
for name, run in (("same", same), ("default", default)):
    t0 = time.perf_counter()
    r = run()
    out[name + "_s"] = time.perf_counter() - t0
    out[name + "_nfev"] = int(r.nfev)
    out[name + "_status"] = int(r.status)
    if name == "same":
        out["theta_10s"] = [float(v) for v in theta(r)[::10]]
print(json.dumps(out))
"""

_COUNT_RHS = """
import numpy as np
ROOT = os.environ["PYTHONPATH"]
{side}
for _ in range(N):
    f(0.0, y)
"""

_COUNT_RUN = """
import numpy as np
ROOT = os.environ["PYTHONPATH"]
{side}
for _ in range(N):
    same()
"""


def baseline(path: str | None, scratch: Path) -> Path:
    """A checkout of the baseline: ``path``, or the commit exported by git."""
    if path:
        return Path(path).resolve()
    where = scratch / "baseline"
    where.mkdir()
    archive = subprocess.run(["git", "archive", "--format=tar", BASELINE], cwd=REPO,
                             capture_output=True, check=True).stdout
    tar = scratch / "baseline.tar"
    tar.write_bytes(archive)
    with tarfile.open(tar) as t:
        t.extractall(where, filter="data")
    return where


def measure(side: str, root: Path, env: dict) -> dict:
    code = _TIMING.format(side=SIDES[side].format(state=STATE))
    out = subprocess.run([sys.executable, "-c", code, str(root)], env=env, cwd=root,
                         capture_output=True, text=True, check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def count(template: str, side: str, root: Path, env: dict, reps: int) -> float:
    code = template.format(side=SIDES[side].format(state=STATE))
    return (instructions(code, reps, root, env) - instructions(code, 0, root, env)) / reps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--baseline", metavar="PATH", help=f"a checkout of {BASELINE}")
    ap.add_argument("--no-valgrind", action="store_true", help="no instruction counts")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="simulate-rotor-") as tmp:
        scratch = Path(tmp)
        roots = {"before": baseline(args.baseline, scratch), "after": REPO}
        envs = {side: {**os.environ, "FORMAC_CACHE": str(scratch / f"cache-{side}"),
                       "PYTHONPATH": str(roots[side])} for side in SIDES}
        for side in SIDES:  # derive once (the cache), outside the timings
            measure(side, roots[side], envs[side])
        rounds = {side: [] for side in SIDES}
        for _ in range(args.rounds):
            for side in SIDES:
                rounds[side].append(measure(side, roots[side], envs[side]))
        counts = {}
        if not args.no_valgrind and shutil.which("valgrind"):
            for side in SIDES:
                counts[side] = {
                    "rhs": count(_COUNT_RHS, side, roots[side], envs[side], 2000),
                    "run": count(_COUNT_RUN, side, roots[side], envs[side], 1)}
        ops = json.loads(next((scratch / "cache-after").glob("*/summary.json")).read_text())
    med = {side: {k: statistics.median(r[k] for r in rows) for k in
                  ("rhs_us", "same_s", "default_s")} for side, rows in rounds.items()}
    last = {side: rows[-1] for side, rows in rounds.items()}
    theta = max(abs(a - b) for a, b in zip(last["before"]["theta_10s"],
                                           last["after"]["theta_10s"], strict=True))
    print(f"{'':24}{'before':>12}{'after':>12}{'ratio':>9}")
    rows = [("one RHS (us)", "rhs_us"), ("100 s, same outputs (s)", "same_s"),
            ("100 s, own defaults (s)", "default_s")]
    for title, key in rows:
        b, a = med["before"][key], med["after"][key]
        print(f"{title:24}{b:12.4g}{a:12.4g}{a / b:9.3f}")
    for side in SIDES:
        print(f"{side}: right-hand sides {last[side]['same_nfev']} (same outputs), "
              f"{last[side]['default_nfev']} (own defaults)")
    if counts:
        for key, title in (("rhs", "instructions per RHS"), ("run", "instructions, 100 s run")):
            b, a = counts["before"][key], counts["after"][key]
            print(f"{title:24}{b:12.4g}{a:12.4g}{a / b:9.3f}")
    print(f"theta every 10 s: largest difference {theta:.2e} rad (must be <= 1e-9)")
    cse = ops["operations"]["rhs"]["cse"]
    print(f"generated rhs (with CSE): {cse['adds']} adds, {cse['mults']} mults, "
          f"{cse['calls']} calls, {cse['assigns']} assignments")
    out = {"baseline": BASELINE, "rounds": rounds, "medians": med, "instructions": counts,
           "theta_max_difference_rad": theta, "rhs_operations": ops["operations"]["rhs"],
           "ratios": {k: med["after"][k] / med["before"][k] for _, k in rows}}
    path = HERE / "results" / "simulate_rotor.json"
    write_atomic(path, json.dumps(out, indent=2) + "\n", parents=True)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

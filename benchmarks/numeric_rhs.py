"""Cost of the general numeric layer against rotor_example's own path, same run.

The paper's rotor as a model folder (tests/numeric/rotor_folder.py: today's
derived X, Y, K, H and the kinematics of Eqs. 27-33 as formac terms, printed
by formac's numpy printer), evaluated and simulated by ``formac.numeric``,
side by side with ``rotor_example``'s ``rhs_function`` and ``simulate``:

* one right-hand side on one 15-state (median of interleaved timeit rounds,
  and, when valgrind is installed, instructions per call, which do not
  wander with the machine's load);
* the paper's 100 s run at rtol 1e-10 (atol 1e-12), both with outputs every
  1 s (interleaved repeats, medians), and each with its own default outputs
  (rotor_example: every step; formac.numeric: every 1 s);
* theta every 10 s of both runs (they must agree to 1e-9 rad);
* with ``--run-instructions``, the instructions of the 100 s run.

Targets: one RHS no slower than rotor_example's (~12 us), the 100 s run no
slower than ~0.19 s.  Prints a table and writes
benchmarks/results/numeric_rhs.json.  Run:
``python benchmarks/numeric_rhs.py [--repeats N] [--no-valgrind]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(HERE))

from formac.numeric.files import write_atomic  # noqa: E402
from formac.numeric.model import Model  # noqa: E402
from rotor_example import PAPER_PARAMS, load_model  # noqa: E402
from tests.numeric.rotor_folder import write_rotor_folder  # noqa: E402

Q, U = 0.3, [0.1, 0.2, 0.3, 1.0, 0.5, 0.6, 0.7]

_CALLS = """
os.environ['FORMAC_CACHE'] = {cache!r}
from rotor_example import PAPER_PARAMS, load_model
from formac.numeric.model import Model
old = load_model()
if {new!r}:
    m = Model.load({folder!r})
    f, y = m.rhs(), m.state({{'Q': {q!r}, 'U': {u!r}}})
else:
    f = old.rhs_function(PAPER_PARAMS)
    y = old.initial_state({q!r}, {u!r}, [0, 0, 0, 1], [0, 0, 0])
f(0.0, y)
for _ in range(N):
    {call}
"""


def _instructions(folder: Path, cache: str, run: bool = False) -> dict | None:
    """Instructions of one RHS (or, with ``run``, of the 100 s run with outputs
    every 1 s), old and new."""
    if shutil.which("valgrind") is None:
        return None
    from instructions import instructions

    out = {}
    reps = 1 if run else 2000
    for name, new in (("rotor_example", False), ("formac.numeric", True)):
        call = (("m.simulate(t_end=100.0)" if new else "old.simulate(PAPER_PARAMS, t_end=100.0, "
                 "t_eval=[float(k) for k in range(101)])") if run else "f(0.0, y)")
        code = "import os\n" + _CALLS.format(cache=cache, new=new, folder=str(folder), q=Q, u=U,
                                             call=call)
        out[name] = (instructions(code, reps) - instructions(code, 0)) / reps
    return out


def _median_us(f, y, rounds: int = 9, number: int = 2000) -> list:
    return [timeit.timeit(lambda: f(0.0, y), number=number) / number * 1e6
            for _ in range(rounds)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--no-valgrind", action="store_true")
    ap.add_argument("--run-instructions", action="store_true",
                    help="also count the instructions of the 100 s run (two minutes more)")
    args = ap.parse_args(argv)
    cache = os.environ.setdefault("FORMAC_CACHE", tempfile.mkdtemp(prefix="formac-bench-"))
    legacy = load_model()
    folder = write_rotor_folder(Path(tempfile.mkdtemp(prefix="formac-rotor-")), legacy)
    model = Model.load(folder)
    f_old = legacy.rhs_function(PAPER_PARAMS)
    y_old = legacy.initial_state(Q, U, [0, 0, 0, 1], [0, 0, 0])
    f_new, y_new = model.rhs(), model.state({"Q": Q, "U": U})
    old_us, new_us = [], []
    for _ in range(5):  # interleaved rounds
        old_us += _median_us(f_old, y_old, 3)
        new_us += _median_us(f_new, y_new, 3)
    rhs = {"rotor_example_us": statistics.median(old_us),
           "formac_numeric_us": statistics.median(new_us)}
    rhs["ratio"] = rhs["formac_numeric_us"] / rhs["rotor_example_us"]
    counts = None if args.no_valgrind else _instructions(folder, cache)
    if counts:
        rhs["instructions"] = counts
        rhs["instructions_ratio"] = counts["formac.numeric"] / counts["rotor_example"]

    every_second = np.arange(0.0, 100.01, 1.0)
    cases = {
        "rotor_example, outputs every 1 s": lambda: legacy.simulate(
            PAPER_PARAMS, t_end=100.0, rtol=1e-10, atol=1e-12, t_eval=every_second),
        "formac.numeric, outputs every 1 s": lambda: model.simulate(
            t_end=100.0, rtol=1e-10, atol=1e-12),
        "rotor_example, its default (every step)": lambda: legacy.simulate(
            PAPER_PARAMS, t_end=100.0, rtol=1e-10, atol=1e-12),
    }
    for run in cases.values():
        run()  # warm
    times = {k: [] for k in cases}
    results = {}
    for _ in range(args.repeats):
        for name, run in cases.items():
            t0 = time.perf_counter()
            results[name] = run()
            times[name].append(time.perf_counter() - t0)
    runs = [{"case": name, "seconds_median": statistics.median(ts), "seconds_min": min(ts),
             "nfev": int(results[name].nfev)} for name, ts in times.items()]
    run_counts = _instructions(folder, cache, run=True) if args.run_instructions and \
        not args.no_valgrind else None
    new = model.simulate(t_end=100.0, output_step=10.0)
    old = legacy.simulate(PAPER_PARAMS, t_end=100.0, t_eval=np.arange(0.0, 100.01, 10.0))
    dtheta = float(np.abs(new.THETA - old.theta).max())

    print("one right-hand side, 15 states (median of interleaved rounds)")
    print(f"  rotor_example.rhs_function   {rhs['rotor_example_us']:7.2f} us")
    print(f"  formac.numeric Model.rhs     {rhs['formac_numeric_us']:7.2f} us   "
          f"(x{rhs['ratio']:.3f})")
    if counts:
        print(f"  instructions per call        {counts['rotor_example']:9,.0f}  ->  "
              f"{counts['formac.numeric']:9,.0f}   (x{rhs['instructions_ratio']:.3f})")
    print("the paper's 100 s run, DOP853 rtol 1e-10 atol 1e-12")
    for row in runs:
        print(f"  {row['case']:42s} {row['seconds_median']:7.3f} s (min "
              f"{row['seconds_min']:.3f})  nfev {row['nfev']}")
    if run_counts:
        print(f"  instructions, outputs every 1 s  {run_counts['rotor_example'] / 1e6:9,.1f} M  ->"
              f"  {run_counts['formac.numeric'] / 1e6:9,.1f} M   (x"
              f"{run_counts['formac.numeric'] / run_counts['rotor_example']:.3f})")
    print(f"K(0) = {new.KE[0]:.4f} N-m, H(0) = {new.HABS[0]:.4f} kg-m^2/s; "
          f"max |theta - theta_rotor_example| every 10 s = {dtheta:.2e} rad")
    out = {"rhs": rhs, "runs": runs, "run_instructions": run_counts,
           "K0": float(new.KE[0]), "H0": float(new.HABS[0]),
           "theta_max_difference_rad": dtheta,
           "theta_deg": np.degrees(new.THETA).tolist(),
           "loadavg": os.getloadavg() if hasattr(os, "getloadavg") else None}
    path = HERE / "results" / "numeric_rhs.json"
    write_atomic(path, json.dumps(out, indent=2) + "\n", parents=True)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

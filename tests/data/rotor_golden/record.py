"""Record the rotor's numbers of a checkout of formac before the general
numeric layer (main at 2037f3b; commit 02c0d88 writes the same numbers), for
the tests of the general path.

Run with that checkout first on ``sys.path`` (``PYTHONPATH=BASE``) and a
scratch derivation cache; it writes ``golden.json`` next to this file:

* ``paper``: the paper's 100 s case as ``python -m rotor_example simulate``
  ran it (DOP853, rtol 1e-10, atol 1e-12, outputs every 0.1 s): theta, the
  Euler parameters and the position every 10 s, K(0), |H|(0), their largest
  relative drift, the right-hand sides;
* ``scenes``: each shipped scene as ``--scene`` ran it: theta where the
  report printed it, K and |H| at the start and the end, the effect's work
  at the end, the speeds at the end;
* ``work_precision``: the rotor and rigid-body problems of the accuracy
  report over their default ladders, one repeat each: per point the error,
  the final error, the right-hand sides and the status (times are left out:
  they are the machine's, not the program's).

    git archive 2037f3b | tar -x -C /tmp/base
    cp tests/data/rotor_golden/record.py /tmp/rec/
    PYTHONPATH=/tmp/base FORMAC_CACHE=/tmp/c python /tmp/rec/record.py 2037f3b

(the copy keeps this checkout's rotor_example off ``sys.path``; the argument
names the recorded tree in the file).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

from rotor_example import PAPER_PARAMS, accuracy, load_model
from rotor_example.scene import load_scene


def report_rows(t, theta):
    """The (t, theta) rows the command line's report printed."""
    step = 10.0 if t[-1] <= 200 else 10.0 ** math.floor(math.log10(t[-1] / 10))
    rows = []
    for tt in np.arange(0.0, t[-1] + 1e-9, step):
        i = int(np.argmin(np.abs(t - tt)))
        rows.append([float(t[i]), float(theta[i])])
    return rows


def run_summary(r):
    return {"theta": report_rows(r.t, r.theta), "K": [float(r.K[0]), float(r.K[-1])],
            "H": [float(r.H[0]), float(r.H[-1])],
            "K_drift": float(np.abs(r.K / r.K[0] - 1).max()) if r.K[0] else None,
            "H_drift": float(np.abs(r.H / r.H[0] - 1).max()) if r.H[0] else None,
            "work": {k: float(v[-1]) for k, v in r.work.items()},
            "u_end": [float(x) for x in r.u[:, -1]], "nfev": int(r.nfev)}


def main() -> int:
    model = load_model()
    t_eval = np.linspace(0.0, 100.0, 1001)
    paper = model.simulate(PAPER_PARAMS, t_end=100.0, rtol=1e-10, atol=1e-12, t_eval=t_eval)
    scenes = {}
    for name in ("paper", "spin_up", "damped_rotor", "gravity_gradient"):
        sc = load_scene(f"{name}.toml")
        sc.outputs = tuple(dict.fromkeys((*sc.outputs, "u", "K", "H")))
        scenes[name] = run_summary(sc.run())
    points = {}
    problems = accuracy.make_problems(["rotor", "rigid"], model)
    for problem in problems:
        pts = accuracy.run_problem(problem, accuracy.LADDERS[problem.name], repeats=1)
        points[problem.name] = [{"method": p.method, "setting": p.setting, "error": p.error,
                                 "final_error": p.final_error, "rhs_calls": p.rhs_calls,
                                 "status": p.status} for p in pts]
    commit = sys.argv[1] if len(sys.argv) > 1 else subprocess.run(
        ["git", "rev-parse", "HEAD"], capture_output=True, text=True,
        cwd=Path(accuracy.__file__).parent).stdout.strip()
    out = {"recorded_from": commit or "an exported tree",
           "paper": run_summary(paper) | {
               "theta_every_10s": [float(paper.theta[i]) for i in range(0, 1001, 100)],
               "quat_every_10s": paper.quat[:, ::100].T.tolist(),
               "x_every_10s": paper.x[:, ::100].T.tolist()},
           "scenes": scenes, "work_precision": points}
    path = Path(__file__).with_name("golden.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""What each scene effect costs (issue: scenes), as a ratio to the base scene.

For the base scene (no effect: the paper's program without F and T), each
effect alone, and all together, measures:

* derivation: the CPU time of the formac run of the scene's program (in a
  fresh interpreter each time: formac interns its terms, and a second
  derivation in one process reuses them), and the code generation (deck and
  numpy modules) separately;
* the operation count of the generated X and Y (with shared subexpressions);
* the CPU time of one right-hand side (generated X and Y, the effect's
  leaves, the Cholesky solve, the kinematics);
* the wall time (and CPU time) of a 100 s run (DOP853, rtol 1e-10, atol
  1e-12, output every 0.1 s of theta, K and H), and its right-hand-side count
  (a run's time also depends on how the effect changes the motion).

Each time is the minimum over ``--repeats`` rounds (twice as many for the
derivation) in which the cases take turns (the machine may be shared: the
minimum is the least disturbed).

Every run starts from the paper's state (u4 = 1 rad/s), except the locked
rotor (u4 must be 0: u = (0.2, 0.1, 0.05, 0, 0, 0, 0)).  "all" is every
effect but rotor_locked (which excludes the hinge effects); "all, locked" is
rotor_locked with the loads and the gravity gradient.

Prints the table and writes benchmarks/results/scene_cost.json.
Run: ``python benchmarks/scene_cost.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np
import scipy

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from rotor_example import effects as fx  # noqa: E402
from rotor_example.derivation import derive, write_products  # noqa: E402
from rotor_example.scene import parse_scene  # noqa: E402

SETTINGS = {
    "external_force": "value = [1.0, -2.0, 0.5]",
    "external_torque": "value = [0.5, 1.0, -1.0]",
    "hinge_motor": "torque = 0.5",
    "hinge_friction": "c = 0.5",
    "hinge_spring": "k = 5.0",
    "gravity_gradient": "radius = 7.0e6",
    "rotor_locked": "",
}
TERMS = ("external_force", "external_torque", "hinge_motor", "hinge_friction", "hinge_spring",
         "gravity_gradient")
CASES = {"base": (), **{e: (e,) for e in (*TERMS, "rotor_locked")}, "all": TERMS,
         "all, locked": ("external_force", "external_torque", "gravity_gradient",
                         "rotor_locked")}


def scene_text(effects) -> str:
    text = "[scene]\nt_end = 100.0\noutput_step = 0.1\n"
    if "rotor_locked" in effects:
        text += "[initial]\nu = [0.2, 0.1, 0.05, 0.0, 0.0, 0.0, 0.0]\n"
    text += '[outputs]\nquantities = ["theta", "K", "H"]\n'
    return text + "".join(f"[effects.{e}]\n{SETTINGS[e]}\n" for e in effects)


def _derive_fresh(names) -> float:
    """The formac run of the program in a fresh interpreter: formac interns its
    terms, so in one process a derivation would reuse the terms of the one
    before it."""
    code = ("import time; from rotor_example import effects as fx; "
            "from rotor_example.derivation import derive; "
            f"p = fx.program({list(names)!r}); t0 = time.process_time(); derive(p); "
            "print(time.process_time() - t0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=REPO)
    return float(out.stdout.strip().splitlines()[-1])


class Case:
    """One scene, its model and a state to time the right-hand side at."""

    def __init__(self, effects) -> None:
        self.scene = parse_scene(scene_text(effects), "<benchmark>")
        self.names = self.scene.effect_names
        self.program = fx.program(self.names)
        self.model = self.scene.model()
        fixed, dynamic = self.scene.drivers().segment(0.0, self.scene.t_end)
        self.f = self.model.rhs_function(self.scene.params, fixed=fixed, dynamic=dynamic)
        u = np.array([0.1, 0.2, 0.3, 0.0 if self.model.locked else 1.0, 0.5, 0.6, 0.7])
        self.y = self.model.initial_state(0.3, u, [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
        self.times: dict = {"derive_s": [], "codegen_s": [], "rhs_us": [], "run_s": [],
                            "run_cpu_s": []}
        self.summary: dict = {}
        self.nfev = 0

    def round(self) -> None:
        """One timing of everything (the cases take turns, so a change of the
        machine's load falls on all of them)."""
        d = derive(self.program)
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            self.summary = write_products(d, Path(tmp), self.names, fx.speeds(self.names))
            self.times["codegen_s"].append(time.perf_counter() - t0)
        n = 1000
        self.times["rhs_us"].append(min(timeit.repeat(
            lambda: self.f(0.0, self.y), number=n, repeat=5, timer=time.process_time)) / n * 1e6)
        t0, c0 = time.perf_counter(), time.process_time()
        r = self.scene.run(self.model)
        self.times["run_s"].append(time.perf_counter() - t0)
        self.times["run_cpu_s"].append(time.process_time() - c0)
        assert r.success, r.message
        self.nfev = int(r.nfev)

    def row(self) -> dict:
        xy = self.summary["operations"]["xy"]
        return {"effects": list(self.names), **{k: min(v) for k, v in self.times.items()},
                "xy_operations": xy["operations"], "xy_adds": xy["adds"],
                "xy_mults": xy["mults"], "xy_divs": xy["divs"], "nfev": self.nfev,
                "size": len(self.model.speeds)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    os.environ.setdefault("FORMAC_CACHE", tempfile.mkdtemp(prefix="scene-cost-"))
    cases = {name: Case(effects) for name, effects in CASES.items()}
    for _ in range(args.repeats):
        for case in cases.values():
            case.round()
    for _ in range(2 * args.repeats):  # the noisiest figure: twice as many samples
        for case in cases.values():
            case.times["derive_s"].append(_derive_fresh(case.names))
    rows = {name: case.row() for name, case in cases.items()}
    base = rows["base"]
    keys = ("derive_s", "xy_operations", "rhs_us", "run_s", "run_cpu_s")
    for row in rows.values():
        row["ratio"] = {k: row[k] / base[k] for k in keys}
    print(f"base scene: derivation {base['derive_s']:.3f} s (+ code generation "
          f"{base['codegen_s']:.3f} s), X and Y {base['xy_operations']} operations, one RHS "
          f"{base['rhs_us']:.1f} µs, 100 s run {base['run_s']:.3f} s ({base['nfev']} RHS)")
    print(f"{'scene':16} {'X':>5} {'derive':>7} {'ops X,Y':>8} {'RHS':>6} {'run 100 s':>10} "
          f"{'(cpu)':>6} {'nfev':>7}   (ratios to the base scene)")
    for name, row in rows.items():
        rr = row["ratio"]
        print(f"{name:16} {row['size']}x{row['size']} {rr['derive_s']:7.2f} "
              f"{rr['xy_operations']:8.2f} {rr['rhs_us']:6.2f} {rr['run_s']:10.2f} "
              f"{rr['run_cpu_s']:6.2f} {row['nfev']:7d}")
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).parent, check=False).stdout.strip()
    except OSError:
        sha = ""
    out = {"rows": rows, "machine": {
        "python": platform.python_version(), "numpy": np.__version__,
        "scipy": scipy.__version__, "cpus": os.cpu_count(), "platform": platform.platform(),
        "load_average": list(os.getloadavg()), "git_sha": sha}}
    path = Path(__file__).resolve().parent / "results" / "scene_cost.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

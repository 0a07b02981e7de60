"""What each scene effect costs, as a ratio to the base scene.

For the base scene (no effect: rotor.formac with F = T = 0 as constants),
each effect alone, and all together, measures:

* derivation: the formac run of ``rotor.formac`` with the scene's effect
  files and constants (in a fresh interpreter each time: formac interns its
  terms, and a second derivation in one process reuses them), and the code
  generation of its model folder separately;
* the operation count of the generated right-hand side (X, Y, the rates,
  with shared subexpressions);
* the CPU time of one right-hand side (the generated code, the Cholesky
  solve);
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

from formac.numeric.files import write_atomic  # noqa: E402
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


def _derive_fresh(scene) -> tuple[float, float]:
    """``(derivation, code generation)`` seconds of the scene's model in a
    fresh interpreter: formac interns its terms, so in one process a
    derivation would reuse the terms of the one before it."""
    g = scene.general()
    effects = [(str(p), Path(p).read_text()) for p in g.effects]
    code = ("import json, sys, tempfile; from formac.derivation import derive_model; "
            "e, c = json.loads(sys.argv[1]); text = open(sys.argv[2]).read(); "
            "f = derive_model(text, sys.argv[2], effects=[tuple(x) for x in e], constants=c, "
            "folder=tempfile.mkdtemp(), use_cache=False); "
            "s = json.load(open(f / 'summary.json')); "
            "print(s['derive_seconds'], s['codegen_seconds'])")
    out = subprocess.run([sys.executable, "-c", code, json.dumps([effects, g.constants]),
                          str(g.model)], capture_output=True, text=True, check=True, cwd=REPO)
    derive_s, codegen_s = out.stdout.split()
    return float(derive_s), float(codegen_s)


class Case:
    """One scene, its model and a state to time the right-hand side at."""

    def __init__(self, effects) -> None:
        self.scene = parse_scene(scene_text(effects), "<benchmark>")
        self.names = self.scene.effect_names
        self.model = self.scene.model()
        m = self.model.model
        options = self.scene.general().simulate_options()
        self.f = m.rhs(options["params"], schedules=options["schedules"])
        u = [0.1, 0.2, 0.3, 0.0 if m.locked else 1.0, 0.5, 0.6, 0.7]
        self.y = m.state({"Q": 0.3, "U": u})
        self.times: dict = {"derive_s": [], "codegen_s": [], "rhs_us": [], "run_s": [],
                            "run_cpu_s": []}
        self.summary = self.model.summary
        self.nfev = 0

    def round(self) -> None:
        """One timing of everything (the cases take turns, so a change of the
        machine's load falls on all of them)."""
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
        xy = self.summary["operations"]["rhs"]["cse"]
        return {"effects": list(self.names), **{k: min(v) for k, v in self.times.items()},
                "xy_operations": xy["operations"], "xy_adds": xy["adds"],
                "xy_mults": xy["mults"], "xy_divs": xy["divs"], "nfev": self.nfev,
                "size": len(self.model.model.free)}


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
            derive_s, codegen_s = _derive_fresh(case.scene)
            case.times["derive_s"].append(derive_s)
            case.times["codegen_s"].append(codegen_s)
    rows = {name: case.row() for name, case in cases.items()}
    base = rows["base"]
    keys = ("derive_s", "xy_operations", "rhs_us", "run_s", "run_cpu_s")
    for row in rows.values():
        row["ratio"] = {k: row[k] / base[k] for k in keys}
    print(f"base scene: derivation {base['derive_s']:.3f} s (+ code generation "
          f"{base['codegen_s']:.3f} s), the right-hand side {base['xy_operations']} "
          "operations, one RHS "
          f"{base['rhs_us']:.1f} µs, 100 s run {base['run_s']:.3f} s ({base['nfev']} RHS)")
    print(f"{'scene':16} {'X':>5} {'derive':>7} {'ops rhs':>8} {'RHS':>6} {'run 100 s':>10} "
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
    write_atomic(path, json.dumps(out, indent=2) + "\n", parents=True)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

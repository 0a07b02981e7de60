"""Benchmark: instructions executed per workload, counted by valgrind (callgrind).

Wall-clock times on a shared 2-core machine wander by 10-30 % from run to
run; the number of instructions a workload executes does not (to a fraction
of a percent, with PYTHONHASHSEED fixed).  So this is the measure to compare
two versions of the code by: run it before and after a change.  Each
workload runs in a fresh ``python`` under ``valgrind --tool=callgrind``
twice, once with 0 and once with ``n`` repetitions of its measured part, and
the difference divided by ``n`` is reported (start-up and set-up cancel).

Workloads: the Appendix A derivation (parse + run, a fresh intern table
each time), parsing Appendix A alone, ``EXPAND((A+B+C+D+E)**15)`` from a
swept table, and the paper's steps X2, X5, X6 and X7 warm.

Prints a table and writes ``benchmarks/results/instructions.json``; says so
and exits 0 when valgrind is not installed (it is optional: ``apt-get install
valgrind``).

Usage::

    python benchmarks/instructions.py [--only derive,parse,...]

With ``--only``, the other workloads' rows already in the JSON are kept.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

from formac.numeric.files import write_atomic  # noqa: E402


def setup(root: Path = REPO) -> str:
    """The head of a workload run from the checkout ``root``: its packages and
    benchmarks on the path, ``N`` the repetitions."""
    return (f"import os, sys\nsys.path.insert(0, {str(root)!r}); "
            f"sys.path.insert(0, {str(root / 'benchmarks')!r})\n"
            "N = int(os.environ['FORMAC_REPS'])\n")

WORKLOADS = {
    "derive": ("Appendix A, parse + run (fresh table)", 1, """
import derive_rotor as dr
from formac.core.term import sweep
src = dr.appendix_a_path().read_text()
for _ in range(N):
    sweep()
    dr.formac_run(src)
"""),
    "parse": ("parse Appendix A", 5, """
import derive_rotor as dr
from formac.lang.parser import parse_program
src = dr.appendix_a_path().read_text()
parse_program(src)
for _ in range(N):
    parse_program(src)
"""),
    "expand15": ("EXPAND((A+B+C+D+E)**15), swept table", 2, """
from formac import expand, sym
from formac.core.term import sweep
A, B, C, D, E = (sym(x) for x in "ABCDE")
e = (A + B + C + D + E) ** 15
for _ in range(N):
    sweep()
    r = expand(e)
    del r
"""),
}
for _name, _call in (("X2", "expand(X1)"), ("X5", "deriv(X4, T)"),
                     ("X6", "deriv(X4, T, rules=rules)"), ("X7", "replace(X6, S, ST, Co, CT)")):
    WORKLOADS[_name] = (f"paper step {_name} = {_call}, warm", 2000, f"""
from formac import ChainRules, deriv, expand, fn, impl, replace, sym
A, B, C, D, T, Q, QD, ST, CT = (sym(x) for x in ["A", "B", "C", "D", "T", "Q", "QDOT", "ST", "CT"])
X1 = C * (A + B) ** 3
X4 = D * T * fn("SIN", T) + impl(Q, [T])
rules = ChainRules()
rules.declare(Q, QD)
X6 = deriv(X4, T, rules=rules)
S, Co = fn("SIN", T), fn("COS", T)
keep = {_call}
for _ in range(N):
    {_call}
""")


def instructions(code: str, reps: int, root: Path = REPO, env=None) -> int:
    """Instructions of ``code`` run with ``N = reps`` from the checkout ``root``."""
    env = dict(os.environ if env is None else env, FORMAC_REPS=str(reps), PYTHONHASHSEED="0")
    out = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
         sys.executable, "-c", setup(root) + code],
        env=env, capture_output=True, text=True, check=True)
    m = re.search(r"I\s+refs:\s+([\d,]+)", out.stderr)
    if m is None:
        raise RuntimeError(f"no instruction count in valgrind's output:\n{out.stderr[-2000:]}")
    return int(m.group(1).replace(",", ""))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="comma-separated workloads: " + ",".join(WORKLOADS))
    ap.add_argument("--out", default=str(HERE / "results" / "instructions.json"))
    args = ap.parse_args(argv)
    if shutil.which("valgrind") is None:
        print("valgrind is not installed: nothing measured (apt-get install valgrind)")
        return 0
    names = args.only.split(",") if args.only else list(WORKLOADS)
    unknown = [n for n in names if n not in WORKLOADS]
    if unknown:
        ap.error(f"unknown workload(s) {', '.join(unknown)}; choose from {', '.join(WORKLOADS)}")
    rows = []
    print(f"{'workload':48s} {'instructions per repetition':>28s}")
    for name in names:
        what, reps, code = WORKLOADS[name]
        per = (instructions(code, reps) - instructions(code, 0)) / reps
        rows.append({"workload": name, "what": what, "repetitions": reps,
                     "instructions": round(per)})
        print(f"{what:48s} {per:28,.0f}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.only and out.is_file():  # keep the other workloads' rows (in their order)
        measured = {r["workload"]: r for r in rows}
        try:
            old = json.loads(out.read_text()).get("rows", [])
        except (OSError, ValueError):
            old = []
        kept = [measured.pop(r["workload"], r) for r in old if r.get("workload") in WORKLOADS]
        rows = kept + list(measured.values())
    write_atomic(out, json.dumps({"benchmark": "instructions per workload (callgrind)",
                                  "python": sys.version.split()[0], "rows": rows},
                                 indent=2) + "\n")
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

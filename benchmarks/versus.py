"""Benchmark: this checkout against another one (a baseline), in the same run.

Wall-clock times on a shared machine drift; two versions are compared fairly
only side by side.  This runs the formac workloads of ``kernel.py`` (the
paper's steps warm and cold, ``EXPAND((A+B+C+D+E)**k)``, the rotation-matrix
job) and ``derive_rotor.py`` (Appendix A from a fresh table, and warm) in
rounds, each round once in a fresh ``python`` per checkout, the two in
alternating order (ABBA), each importing its own ``formac`` and its own
benchmark module.  For every measure it reports the median over rounds of
each side and the median of the per-round ratios this / baseline (below 1:
this checkout is faster).  With ``--instructions`` it also runs each
checkout's ``instructions.py`` (valgrind) and compares the counts.

Make a baseline checkout with ``git worktree add ../base <commit>``; the two
benchmark modules must offer the same functions (``kernel.bench_paper``,
``bench_expand``, ``bench_dcm``, ``derive_rotor.time_formac``).

Prints a table and writes ``benchmarks/results/versus.json``.

Usage::

    python benchmarks/versus.py --base ../base [--rounds 7] [--quick] [--instructions]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

from formac.numeric.files import write_atomic  # noqa: E402

# Run in a fresh python per checkout: prints {measure: seconds} as JSON.
_WORKLOAD = """
import gc, json, sys
sys.path[:0] = [{repo!r}, {bench!r}]
import derive_rotor, kernel
calls, repeats, derive_repeats = {calls}, {repeats}, {derive_repeats}
out = {{}}
gc.collect()
gc.freeze()
for row in kernel.bench_paper(calls, {{}}):
    out[row["step"] + ", warm"] = row["formac_warm_us"] * 1e-6
    out[row["step"] + ", cold"] = row["formac_cold_us"] * 1e-6
for row in kernel.bench_expand((5, 10, 15), repeats, {{}}):
    for mode in ("cold", "warm"):
        out[f"EXPAND k={{row['k']}}, {{mode}}"] = row[f"formac_{{mode}}"]["median_ms"] * 1e-3
for name, row in kernel.bench_dcm(max(5, repeats // 2), {{}}).items():
    if name.startswith("formac_"):
        out["rotation matrix, " + name[7:].replace("_", ", ")] = row["median_ms"] * 1e-3
src = derive_rotor.appendix_a_path().read_text()
fm = derive_rotor.time_formac(src, derive_repeats)
out["Appendix A, fresh table"] = fm["median_s"]
out["Appendix A, warm table"] = fm["warm_median_s"]
print(json.dumps(out))
"""


def run_workload(checkout: Path, calls: int, repeats: int, derive_repeats: int) -> dict:
    code = _WORKLOAD.format(repo=str(checkout), bench=str(checkout / "benchmarks"), calls=calls,
                            repeats=repeats, derive_repeats=derive_repeats)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",
                                                            "FORMAC_CHECK_CANONICAL")}
    env["PYTHONHASHSEED"] = "0"
    res = subprocess.run([sys.executable, "-c", code], cwd=checkout, env=env,
                         capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise SystemExit(f"the workload failed in {checkout}:\n{res.stderr[-3000:]}")
    return json.loads(res.stdout.splitlines()[-1])


def run_instructions(checkout: Path, out: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",
                                                            "FORMAC_CHECK_CANONICAL")}
    subprocess.run([sys.executable, str(checkout / "benchmarks" / "instructions.py"), "--out",
                    str(out)], cwd=checkout, env=env, check=True, capture_output=True)
    return {r["what"]: r["instructions"] for r in json.loads(out.read_text())["rows"]}


def _time(s: float) -> str:
    return f"{s * 1e6:8.1f}us" if s < 1e-3 else f"{s * 1e3:8.2f}ms"


def compare(rounds: list[tuple[dict, dict]]) -> list[dict]:
    rows = []
    for name in rounds[0][0]:
        base = [b[name] for b, _ in rounds]
        this = [t[name] for _, t in rounds]
        rows.append({"measure": name, "base_s": statistics.median(base),
                     "this_s": statistics.median(this),
                     "ratio": statistics.median([t / b for b, t in zip(base, this, strict=True)]),
                     "ratios": [t / b for b, t in zip(base, this, strict=True)]})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="the baseline checkout (a directory)")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--quick", action="store_true", help="fewer calls per measure")
    ap.add_argument("--instructions", action="store_true",
                    help="also compare valgrind instruction counts (instructions.py)")
    ap.add_argument("--out", default=str(HERE / "results" / "versus.json"))
    args = ap.parse_args(argv)
    base = Path(args.base).resolve()
    if not (base / "formac").is_dir() or not (base / "benchmarks" / "kernel.py").is_file():
        ap.error(f"{base} is not a formac checkout with benchmarks/kernel.py")
    calls, repeats, derive_repeats = (100, 3, 3) if args.quick else (1000, 9, 10)
    rounds = []
    for r in range(args.rounds):
        order = [("base", base), ("this", REPO)]
        if r % 2:
            order.reverse()  # ABBA: a drift in the load falls on both alike
        got = {who: run_workload(where, calls, repeats, derive_repeats) for who, where in order}
        rounds.append((got["base"], got["this"]))
        print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)
    rows = compare(rounds)
    width = max(len(r["measure"]) for r in rows)
    print(f"{'measure (median of rounds)':<{width}}  {'base':>10}  {'this':>10}  {'this/base':>9}")
    for r in rows:
        print(f"{r['measure']:<{width}}  {_time(r['base_s'])}  {_time(r['this_s'])}"
              f"  {r['ratio']:9.3f}")
    print(f"{'geometric mean of the ratios':<{width}}  {'':>10}  {'':>10}  "
          f"{statistics.geometric_mean([r['ratio'] for r in rows]):9.3f}")
    report = {"benchmark": "this checkout against a baseline, interleaved rounds (ABBA)",
              "base": str(base), "rounds": args.rounds, "calls": calls, "repeats": repeats,
              "derive_repeats": derive_repeats, "rows": rows}
    if args.instructions:
        if shutil.which("valgrind") is None:
            print("valgrind is not installed: no instruction counts")
        else:
            with tempfile.TemporaryDirectory() as tmp:
                ib = run_instructions(base, Path(tmp) / "base.json")
                it = run_instructions(REPO, Path(tmp) / "this.json")
            irows = [{"workload": w, "base": ib[w], "this": it[w], "ratio": it[w] / ib[w]}
                     for w in ib if w in it]
            report["instructions"] = irows
            print(f"\n{'workload':<48}  {'base':>13}  {'this':>13}  {'this/base':>9}")
            for r in irows:
                print(f"{r['workload']:<48}  {r['base']:13,}  {r['this']:13,}  {r['ratio']:9.4f}")
    out = Path(args.out)
    write_atomic(out, json.dumps(report, indent=2) + "\n", parents=True)
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

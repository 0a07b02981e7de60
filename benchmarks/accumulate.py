"""Benchmark: a script that adds terms to a sum one at a time.

``LET(V = V + I*X(I))`` in a loop of N passes grows V's sum in place
(docs/language.md, "Sums that grow in place"); ``LET(V = V*1 + I*X(I))``
computes the same values but rebuilds the sum at every pass (``V*1`` is not
the target itself).  For each N it runs both scripts, interleaved, in this
process, and reports the median CPU time (``time.process_time``) of the
rounds, the ratio, and checks that both end with the same term.

Prints a table and writes ``benchmarks/results/accumulate.json``.

Usage::

    python benchmarks/accumulate.py [--sizes 500 1000 2000 4000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import gc
import io
import json
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from formac.core.canon import sym  # noqa: E402
from formac.core.term import sweep  # noqa: E402
from formac.lang.interp import run_script  # noqa: E402
from formac.numeric.files import write_atomic  # noqa: E402

FORMS = {"in place": "V + I*X(I)", "rebuilt": "V*1 + I*X(I)"}


def script(n: int, form: str) -> str:
    return f'LET(V = 0); DO I = 1 TO {n}; LET(I = "I"); LET(V = {form}); END;'


def run(text: str):
    sweep()
    gc.collect()
    c0 = time.process_time()
    it = run_script(text, "accumulate.formac", out=io.StringIO())
    return time.process_time() - c0, it.bindings[sym("V")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000, 4000])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--output", type=Path, default=HERE / "results" / "accumulate.json")
    args = ap.parse_args(argv)
    rows = []
    print(f"{'terms':>6s} {'in place s':>11s} {'rebuilt s':>10s} {'ratio':>7s}")
    for n in args.sizes:
        times: dict = {form: [] for form in FORMS}
        values = {}
        for _ in range(args.rounds):
            for form, text in FORMS.items():
                seconds, values[form] = run(script(n, text))
                times[form].append(seconds)
        if values["in place"] is not values["rebuilt"]:
            print(f"N={n}: the two scripts end with different sums")
            return 1
        a, b = (statistics.median(times[form]) for form in FORMS)
        rows.append({"terms": n, "in_place_seconds": a, "rebuilt_seconds": b, "ratio": b / a})
        print(f"{n:6d} {a:11.4f} {b:10.4f} {b / a:6.1f}x")
    write_atomic(args.output, json.dumps({
        "benchmark": "a sum grown one term at a time: in place (V = V + e) and rebuilt "
                     "(V = V*1 + e), CPU seconds (median)", "rounds": args.rounds,
        "rows": rows}, indent=2) + "\n")
    print(f"\nwrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark: derive the rotor spacecraft's equations of motion (Appendix A).

Times parsing + running ``appendix_a.formac`` in-process with formac: the
median of repeats, each from a swept intern table (no term of an earlier run
left, as in a fresh process), the first run, and warm runs that find the
previous run's dropped terms still interned.  Measures the tracemalloc peak
of one run and, when SymPy is importable, times SymPy's derivation of the
same X and Y following the same steps with SymPy's own ``diff``, ``expand``,
``coeff`` and ``subs``, twice: the derivation alone, and the derivation
with the script's printing (each E(J), X(J,K) and Y(J) written once with
SymPy's ``str``, as the formac run's PRINT_OUT writes them).  Both results
are checked against each other numerically at a random point before any
number is reported.  The ratios SymPy / formac are medians over rounds, each
round timing formac (five fresh runs) just before SymPy, so that a change
in the machine's load between the two does not skew them.  Prints a table
and writes ``benchmarks/results/derive_rotor.json``.

Usage::

    python benchmarks/derive_rotor.py [--repeats 20] [--sympy-repeats 5] [--no-sympy]

For reference: the paper's FORMAC run took 27 s on an Amdahl 470 in 196 KB.
"""

from __future__ import annotations

import argparse
import gc
import io
import json
import math
import platform
import random
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

import formac  # noqa: E402
from formac.core.term import sweep  # noqa: E402
from formac.lang.interp import Interpreter  # noqa: E402
from formac.lang.parser import parse_program  # noqa: E402
from formac.numeric.files import write_atomic  # noqa: E402


def appendix_a_path() -> Path:
    """The repository's transcription of the paper's Appendix A program."""
    return REPO / "examples" / "paper" / "appendix_a.formac"


# -- formac ---------------------------------------------------------------------------
def formac_run(src: str) -> dict:
    """Parse and run Appendix A; the X(J,K) and Y(J) it prints."""
    it = Interpreter(printer="linear", out=io.StringIO())
    try:
        it.run(parse_program(src, "appendix_a.formac"))
    finally:
        it.close()
    return {k: v for k, v in it.values().items() if k[0] in "XY"}


def time_formac(src: str, repeats: int) -> dict:
    """Each timed run starts from a swept intern table (no term of an earlier run
    left: what ``formac run`` in a fresh process meets); the warm runs start
    from the table as the previous run left it."""
    sweep()
    gc.collect()
    t0 = time.perf_counter()
    formac_run(src)
    first = time.perf_counter() - t0
    times, warm = [], []
    for _ in range(repeats):
        sweep()
        gc.collect()
        t0 = time.perf_counter()
        formac_run(src)
        times.append(time.perf_counter() - t0)
        gc.collect()
        t0 = time.perf_counter()
        formac_run(src)
        warm.append(time.perf_counter() - t0)
    sweep()
    gc.collect()
    tracemalloc.start()
    formac_run(src)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return {"median_s": statistics.median(times), "min_s": min(times), "first_s": first,
            "warm_median_s": statistics.median(warm), "repeats": repeats,
            "tracemalloc_peak_bytes": peak}


# -- SymPy: the same steps with SymPy's own operations -----------------------------------
def sympy_derive(out=None):
    """Appendix A step by step in SymPy; returns (X dict, Y dict, symbols).
    With ``out`` (a text file), also prints what the script's PRINT_OUT
    statements print, each E(J), X(J,K) and Y(J) as ``NAME = value``, with
    SymPy's own ``str`` (the formac run prints them too)."""
    import sympy as sp

    t = sp.Symbol("T")
    ut = [sp.Function(f"U{j}")(t) for j in range(1, 8)]  # U(J).(T)
    u = sp.symbols("U1:8")  # the atoms U(J) after SQUISH
    ud = sp.symbols("UD1:8")
    q = sp.Function("Q")(t)
    sq, cq = sp.symbols("SQ CQ")
    mb, mr = sp.symbols("MB MR")
    beta, rho = sp.symbols("BETA1:4"), sp.symbols("RHO1:4")
    b, r = sp.symbols("B1:4"), sp.symbols("R1:4")
    f, tq = sp.symbols("F1:4"), sp.symbols("TQ1:4")
    # DIFF(U(J)) = CHAIN(UD(J)); DIFF(Q) = CHAIN(U(4).(T))
    chain = {sp.Derivative(ut[j], t): ud[j] for j in range(7)}
    chain[sp.Derivative(q, t)] = ut[3]

    def deriv_t(e):
        return sp.diff(e, t).subs(chain)

    def squish(e):
        e = e.subs({sp.sin(q): sq, sp.cos(q): cq})
        return e.subs({ut[j]: u[j] for j in range(7)})

    p1, p2 = (1, 2, 0), (2, 0, 1)
    ob = [ut[0], ut[1], ut[2]]
    orr = [ut[0] + ut[3], ut[1], ut[2]]
    alr = [deriv_t(orr[j]) + ob[p1[j]] * orr[p2[j]] - ob[p2[j]] * orr[p1[j]] for j in range(3)]
    cr = [[1, 0, 0], [0, sp.cos(q), -sp.sin(q)], [0, sp.sin(q), sp.cos(q)]]
    p = [b[j] - (r[0] * cr[j][0] + r[1] * cr[j][1] + r[2] * cr[j][2]) for j in range(3)]
    vb = [ut[j + 4] for j in range(3)]
    vr = [vb[j] + deriv_t(p[j]) + ob[p1[j]] * p[p2[j]] - ob[p2[j]] * p[p1[j]] for j in range(3)]
    ab = [deriv_t(vb[j]) + ob[p1[j]] * vb[p2[j]] - ob[p2[j]] * vb[p1[j]] for j in range(3)]
    ar = [deriv_t(vr[j]) + ob[p1[j]] * vr[p2[j]] - ob[p2[j]] * vr[p1[j]] for j in range(3)]
    vb, vr, ab, ar = ([squish(e) for e in v] for v in (vb, vr, ab, ar))
    ir = [[sum(rho[k] * cr[i][k] * cr[j][k] for k in range(3)) for j in range(3)]
          for i in range(3)]
    tb = [u[p1[j]] * u[p2[j]] * (beta[p1[j]] - beta[p2[j]]) - ud[j] * beta[j] for j in range(3)]
    tr = [sum((ir[p1[j]][k] * orr[k]) * orr[p2[j]] - (ir[p2[j]][k] * orr[k]) * orr[p1[j]]
              - ir[j][k] * alr[k] for k in range(3)) for j in range(3)]
    ob, orr, tb, tr = ([squish(e) for e in v] for v in (ob, orr, tb, tr))
    x, y = {}, {}
    for j in range(7):
        e = sum((f[k] - mb * ab[k]) * sp.diff(vb[k], u[j]) - mr * ar[k] * sp.diff(vr[k], u[j])
                + (tq[k] + tb[k]) * sp.diff(ob[k], u[j]) + tr[k] * sp.diff(orr[k], u[j])
                for k in range(3))
        if out is not None:
            out.write(f"E({j + 1}) = {e}\n")
        xe = sp.expand(e)
        for k in range(7):
            xjk = xe.coeff(ud[k])
            xjk = sp.expand(xjk.subs(cq**2, 1 - sq**2))
            xjk = xjk.subs(mr, 0) + mr * xjk.coeff(mr)
            x[f"X({j + 1},{k + 1})"] = xjk
            if out is not None:
                out.write(f"X({j + 1},{k + 1}) = {xjk}\n")
        y[f"Y({j + 1})"] = (-e).subs({ud[k]: 0 for k in range(7)})
        if out is not None:
            out.write(f"Y({j + 1}) = {y[f'Y({j + 1})']}\n")
    names = {"SQ": sq, "CQ": cq, "MB": mb, "MR": mr}
    for i in range(3):
        for key, syms in (("BETA", beta), ("RHO", rho), ("B", b), ("R", r), ("F", f),
                          ("T", tq)):
            names[f"{key}({i + 1})"] = syms[i]
    for j in range(7):
        names[f"U({j + 1})"] = u[j]
    return x, y, names


def _formac_fresh(src: str) -> float:
    sweep()
    gc.collect()
    t0 = time.perf_counter()
    formac_run(src)
    return time.perf_counter() - t0


def time_sympy(repeats: int, src: str, formac_per_round: int = 5) -> dict | None:
    """SymPy's derivation, alone and with printing, in ``repeats`` rounds;
    each round also times formac (the median of ``formac_per_round`` fresh
    runs) just before, so that each round's ratios compare the two under the
    same machine load; the ratios reported are the medians over rounds."""
    try:
        import sympy
        from sympy.core.cache import clear_cache
    except ImportError:
        return None
    times, printing, ratios, ratios_printing = [], [], [], []
    result = None
    for _ in range(repeats):
        fm = statistics.median(_formac_fresh(src) for _ in range(formac_per_round))
        clear_cache()
        gc.collect()
        t0 = time.perf_counter()
        result = sympy_derive()
        times.append(time.perf_counter() - t0)
        clear_cache()
        gc.collect()
        t0 = time.perf_counter()
        sympy_derive(io.StringIO())
        printing.append(time.perf_counter() - t0)
        clear_cache()  # (SymPy's cache would otherwise stay in the heap formac runs in next)
        ratios.append(times[-1] / fm)
        ratios_printing.append(printing[-1] / fm)
    return {"median_s": statistics.median(times), "min_s": min(times), "repeats": repeats,
            "with_printing_median_s": statistics.median(printing),
            "speedup_rounds": ratios, "speedup_with_printing_rounds": ratios_printing,
            "version": sympy.__version__, "result": result}


def check_agreement(formac_values: dict, sympy_result) -> float:
    """Largest relative difference of X and Y between formac and SymPy at a random point."""
    x, y, names = sympy_result
    rng = random.Random(1977)
    qv = rng.uniform(-math.pi, math.pi)
    point = {k: rng.uniform(0.5, 2.0) for k in names}
    point["SQ"], point["CQ"] = math.sin(qv), math.cos(qv)
    fpoint = {formac.parse(k): v for k, v in point.items()}
    spoint = {names[k]: v for k, v in point.items()}
    worst = 0.0
    for key, sval in {**x, **y}.items():
        a = formac.evaluate(formac_values[key], fpoint, exact=False)
        s = float(sval.subs(spoint)) if hasattr(sval, "subs") else float(sval)
        worst = max(worst, abs(a - s) / max(1.0, abs(a)))
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--sympy-repeats", type=int, default=5,
                    help="rounds of SymPy (each with formac timed just before it)")
    ap.add_argument("--no-sympy", action="store_true")
    args = ap.parse_args(argv)

    src = appendix_a_path().read_text()
    values = formac_run(src)
    assert len(values) == 49 + 7, sorted(values)
    fm = time_formac(src, args.repeats)
    sy = None if args.no_sympy else time_sympy(args.sympy_repeats, src)

    report = {
        "benchmark": "parse + run appendix_a.formac (X(1,1)..X(7,7), Y(1)..Y(7))",
        "python": platform.python_version(),
        "machine": platform.machine(),
        "processor": platform.processor() or platform.machine(),
        "formac": fm,
        "paper": {"machine": "Amdahl 470", "seconds": 27, "core_bytes": 196 * 1024},
    }
    rows = [("formac (median, fresh table)", f"{fm['median_s'] * 1e3:9.1f} ms"),
            ("formac (min, fresh table)", f"{fm['min_s'] * 1e3:9.1f} ms"),
            ("formac (first run)", f"{fm['first_s'] * 1e3:9.1f} ms"),
            ("formac (median, warm table)", f"{fm['warm_median_s'] * 1e3:9.1f} ms"),
            ("formac tracemalloc peak", f"{fm['tracemalloc_peak_bytes'] / 2**20:9.2f} MB")]
    if sy is not None:
        worst = check_agreement(values, sy.pop("result"))
        assert worst < 1e-9, f"formac and SymPy disagree (relative difference {worst:g})"
        sy["max_relative_difference"] = worst
        sy["speedup_formac_vs_sympy"] = statistics.median(sy["speedup_rounds"])
        sy["speedup_formac_vs_sympy_with_printing"] = statistics.median(
            sy["speedup_with_printing_rounds"])
        report["sympy"] = sy
        rows += [(f"SymPy {sy['version']} derivation (median)", f"{sy['median_s'] * 1e3:9.1f} ms"),
                 ("SymPy / formac (median of rounds)", f"{sy['speedup_formac_vs_sympy']:9.1f} x"),
                 ("SymPy derivation + printing", f"{sy['with_printing_median_s'] * 1e3:9.1f} ms"),
                 ("SymPy with printing / formac (median of rounds)",
                  f"{sy['speedup_formac_vs_sympy_with_printing']:9.1f} x"),
                 ("  the rounds, alone", "  " + " ".join(
                     f"{r:.1f}" for r in sy["speedup_rounds"])),
                 ("  the rounds, with printing", "  " + " ".join(
                     f"{r:.1f}" for r in sy["speedup_with_printing_rounds"]))]
    rows.append(("paper: FORMAC on Amdahl 470", "   27.0 s, 196 KB"))
    width = max(len(a) for a, _ in rows)
    print(f"{'what':<{width}}  value")
    print(f"{'-' * width}  {'-' * 16}")
    for a, v in rows:
        print(f"{a:<{width}}  {v}")
    out = HERE / "results" / "derive_rotor.json"
    write_atomic(out, json.dumps(report, indent=2) + "\n", parents=True)
    print(f"\nwritten: {out.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

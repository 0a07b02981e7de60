"""Benchmark: the kernel's operations, with SymPy and SymEngine side by side.

Four workloads, each run by formac and, when importable, by SymPy and
SymEngine in the same process (so the numbers share the machine's load):

(a) the paper's FORMAC examples, microseconds per step: ``LET X1 =
    C*(A+B)**3``, ``X2 = EXPAND(X1)``, ``COEFF(X2, C)``, ``COEFF(X2, A**2)``,
    ``X4 = D*T*SIN(T)+Q.(T)``, ``X5 = DERIV(X4, T)``, ``X6`` with
    ``DIFF(Q)=CHAIN(QDOT)``, ``X7 = REPLACE(X6, SIN(T), ST, COS(T), CT)``,
    ``REPLACE(CQ*CQ, CQ*CQ, 1-SQ*SQ)``.  Each step is timed call by call and
    the median reported, "warm" (the step's previous result is still alive, so
    formac's intern table finds its nodes, and SymPy's cache is as the last
    call left it: what ``timeit`` of the step measures, since a dropped term
    stays interned until the next sweep; EXPAND's remembered polynomials and
    REPLACE's remembered substitutions are also as the last call left them, so
    a warm X2 and X7 find their work done, as a warm SymPy call finds its
    cache) and "cold" (results dropped and the intern table swept between
    calls, untimed, so formac builds fresh nodes and its term caches start
    empty; SymPy's cache cleared before each call).  SymEngine has no
    cache: one column.
(b) ``EXPAND((A+B+C+D+E)**k)`` for k = 5, 10, 15: number of terms and ms.
(c) a 3-rotation direction-cosine matrix ``R1(q1)*R2(q2)*R3(q3)`` with
    ``SIN``/``COS`` of the implicit functions ``Q1.(T)``, ``Q2.(T)``,
    ``Q3.(T)``: all 9 entries differentiated in time (with the CHAIN rules
    ``Q(i) -> U(i)``, or without them, giving the kernels ``Q(i)(1).(T)``),
    expanded, and the coefficient of each angular rate taken (27 COEFFs): ms
    for the whole job.  The peers have no CHAIN rules: they differentiate,
    substitute the rate symbols for the derivatives, expand and take
    coefficients.  Every peer's coefficients are checked against formac's at a
    random point before anything is reported.
(d) SymPy and SymEngine columns beside formac's in every table (skipped, with a
    message, when not importable);
(e) ratios (SymPy's time over formac's), and the targets: each paper
    step <= 20 us, k = 15 (3876 terms) <= 15 ms and >= 60x faster than SymPy's
    ``expand``.

Prints a table and writes ``benchmarks/results/kernel.json``.

Usage::

    python benchmarks/kernel.py [--quick] [--no-peers]
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import random
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

import formac  # noqa: E402
from formac import ChainRules, coeff, deriv, evaluate, expand, fn, impl, replace, sym  # noqa: E402
from formac.core.canon import add_seq  # noqa: E402
from formac.core.term import sweep  # noqa: E402
from formac.numeric.files import write_atomic  # noqa: E402

try:
    import sympy
    from sympy.core.cache import clear_cache
except ImportError:  # pragma: no cover - optional peer
    sympy = None
try:
    import symengine
except ImportError:  # pragma: no cover - optional peer
    symengine = None

perf = time.perf_counter


def _no_cache() -> None:
    pass


def _formac_fresh() -> None:
    """Free every dropped term (untimed), so a cold call builds fresh nodes: the
    intern table keeps dropped terms until it sweeps them."""
    sweep()


def per_call(step, calls: int, keep_alive: bool, before=_no_cache) -> list[float]:
    """Seconds of each of ``calls`` calls of ``step``.  ``keep_alive``: hold the
    previous result while the next call runs (warm); else drop it first (cold).
    ``before`` runs untimed before each call (SymPy's cache clearing)."""
    gc.collect()
    keep = step() if keep_alive else None
    out = []
    for _ in range(calls):
        before()
        t0 = perf()
        r = step()
        t1 = perf()
        del r
        out.append(t1 - t0)
    del keep
    return out


def median_us(times: list[float]) -> float:
    return statistics.median(times) * 1e6


def batch_ms(job, repeats: int, keep_alive: bool, before=_no_cache) -> dict:
    """Median and min of ``repeats`` timed runs of ``job``, in ms."""
    times = per_call(job, repeats, keep_alive, before)
    return {"median_ms": statistics.median(times) * 1e3, "min_ms": min(times) * 1e3,
            "repeats": repeats}


# ---- (a) the paper's steps -----------------------------------------------------------

def formac_paper_steps() -> list[tuple[str, object]]:
    """``(name, factory)`` per step: ``factory()`` builds the step's inputs and
    returns the step.  Each step's inputs exist only while it is timed, so a cold
    build of ``X1`` does not find ``X1`` alive as the input of ``EXPAND(X1)``."""
    A, B, C, D, T = (sym(x) for x in "ABCDT")
    Q, QDOT, ST, CT, CQ, SQ = (sym(x) for x in ("Q", "QDOT", "ST", "CT", "CQ", "SQ"))

    def x2():
        return expand(C * (A + B) ** 3)

    def x4():
        return D * T * fn("SIN", T) + impl(Q, [T])

    def chain():
        rules = ChainRules()
        rules.declare(Q, QDOT)
        return rules

    def f_x3():
        X2 = x2()
        return lambda: coeff(X2, C)

    def f_coeff_a2():
        X2, A2 = x2(), A**2
        return lambda: coeff(X2, A2)

    def f_x5():
        X4 = x4()
        return lambda: deriv(X4, T)

    def f_x6():
        X4, rules = x4(), chain()
        return lambda: deriv(X4, T, rules=rules)

    def f_x7():
        X6 = deriv(x4(), T, rules=chain())
        sin_t, cos_t = fn("SIN", T), fn("COS", T)
        return lambda: replace(X6, sin_t, ST, cos_t, CT)

    def f_cq():
        old, new = CQ * CQ, 1 - SQ * SQ
        return lambda: replace(CQ * CQ, old, new)

    def f_x2():
        X1 = C * (A + B) ** 3
        return lambda: expand(X1)

    return [
        ("X1 = C*(A+B)**3", lambda: lambda: C * (A + B) ** 3),
        ("X2 = EXPAND(X1)", f_x2),
        ("X3 = COEFF(X2,C)", f_x3),
        ("COEFF(X2,A**2)", f_coeff_a2),
        ("X4 = D*T*SIN(T)+Q.(T)", lambda: x4),
        ("X5 = DERIV(X4,T)", f_x5),
        ("X6 = DERIV(X4,T), CHAIN(QDOT)", f_x6),
        ("X7 = REPLACE(X6,SIN(T),ST,COS(T),CT)", f_x7),
        ("REPLACE(CQ*CQ,CQ*CQ,1-SQ*SQ)", f_cq),
    ]


def peer_paper_steps(m) -> list[object]:
    """The same steps with SymPy or SymEngine (module ``m``), in the same order."""
    A, B, C, D, T, QDOT, ST, CT, CQ, SQ = m.symbols("A B C D T QDOT ST CT CQ SQ")
    Qf = m.Function("Q")
    X1 = C * (A + B) ** 3
    X2 = m.expand(X1)
    X4 = D * T * m.sin(T) + Qf(T)
    dQ = m.Derivative(Qf(T), T)
    X6 = m.diff(X4, T).subs({dQ: QDOT})
    sin_t, cos_t = m.sin(T), m.cos(T)
    CQ2, SQ2 = CQ * CQ, 1 - SQ * SQ
    return [
        lambda: C * (A + B) ** 3,
        lambda: m.expand(X1),
        lambda: X2.coeff(C),
        lambda: X2.coeff(A, 2),
        lambda: D * T * m.sin(T) + Qf(T),
        lambda: m.diff(X4, T),
        lambda: m.diff(X4, T).subs({dQ: QDOT}),
        lambda: X6.subs({sin_t: ST}).subs({cos_t: CT}),
        lambda: (CQ * CQ).subs({CQ2: SQ2}),
    ]


def bench_paper(calls: int, peers: dict) -> list[dict]:
    rows = []
    peer_steps = {name: peer_paper_steps(m) for name, m in peers.items()}
    for i, (name, factory) in enumerate(formac_paper_steps()):
        step = factory()
        row = {"step": name,
               "formac_warm_us": median_us(per_call(step, calls, True)),
               "formac_cold_us": median_us(per_call(step, calls, False, _formac_fresh))}
        del step
        if "sympy" in peer_steps:
            s = peer_steps["sympy"][i]
            n = max(50, calls // 10)
            row["sympy_warm_us"] = median_us(per_call(s, n, True))
            row["sympy_cold_us"] = median_us(per_call(s, n, False, clear_cache))
        if "symengine" in peer_steps:
            row["symengine_us"] = median_us(per_call(peer_steps["symengine"][i], calls, False))
        rows.append(row)
    return rows


# ---- (b) EXPAND((A+B+C+D+E)**k) ------------------------------------------------------

def bench_expand(ks, repeats: int, peers: dict) -> list[dict]:
    rows = []
    A, B, C, D, E = (sym(x) for x in "ABCDE")
    for k in ks:
        e = (A + B + C + D + E) ** k
        n_terms = len(expand(e).args[1])
        row = {"k": k, "terms": n_terms,
               "formac_warm": batch_ms(lambda e=e: expand(e), repeats, True),
               "formac_cold": batch_ms(lambda e=e: expand(e), repeats, False, _formac_fresh)}
        if "sympy" in peers:
            s = sympy.expand((sum(sympy.symbols("A B C D E"))) ** k)
            assert len(s.args) == n_terms
            se = sum(sympy.symbols("A B C D E")) ** k
            row["sympy_cold"] = batch_ms(lambda se=se: sympy.expand(se), max(3, repeats // 5),
                                         False, clear_cache)
        if "symengine" in peers:
            ee = sum(symengine.symbols("A B C D E")) ** k
            assert len(symengine.expand(ee).args) == n_terms
            row["symengine"] = batch_ms(lambda ee=ee: symengine.expand(ee), repeats, False)
        rows.append(row)
    return rows


# ---- (c) the direction-cosine matrix -------------------------------------------------

def matmul(x, y, add, mul):
    """3x3 product: ``add`` sums a list, ``mul`` multiplies two entries."""
    return [[add([mul(x[i][k], y[k][j]) for k in range(3)]) for j in range(3)]
            for i in range(3)]


def rotations(s, c, zero, one, neg):
    """R1(q1), R2(q2), R3(q3) from the sines ``s`` and cosines ``c``."""
    r1 = [[one, zero, zero], [zero, c[0], neg(s[0])], [zero, s[0], c[0]]]
    r2 = [[c[1], zero, s[1]], [zero, one, zero], [neg(s[1]), zero, c[1]]]
    r3 = [[c[2], neg(s[2]), zero], [s[2], c[2], zero], [zero, zero, one]]
    return r1, r2, r3


def formac_dcm(chain: bool):
    """The job of (c) with formac: 27 coefficients (entry by entry, rate by rate)."""
    T = sym("T")
    names = [sym("Q", (i,)) for i in (1, 2, 3)]
    q = [impl(n, [T]) for n in names]
    if chain:
        rules = ChainRules()
        rates = [sym("U", (i,)) for i in (1, 2, 3)]
        for n, u in zip(names, rates, strict=True):
            rules.declare(n, u)
    else:
        rules = None
        rates = [impl(n, [T], (1,)) for n in names]
    s = [fn("SIN", x) for x in q]
    c = [fn("COS", x) for x in q]
    r1, r2, r3 = rotations(s, c, formac.ZERO, formac.ONE, formac.neg)
    m = matmul(matmul(r1, r2, add_seq, formac.mul), r3, add_seq, formac.mul)
    out = []
    for row in m:
        for entry in row:
            de = expand(deriv(entry, T, rules=rules))
            out.append([coeff(de, u) for u in rates])
    return out


def peer_dcm(mod):
    """The job of (c) with SymPy or SymEngine: diff, rates for derivatives,
    expand, coeff."""
    t = mod.Symbol("T")
    q = [mod.Function(f"Q{i}")(t) for i in (1, 2, 3)]
    rates = list(mod.symbols("U1 U2 U3"))
    to_rates = {mod.Derivative(x, t): u for x, u in zip(q, rates, strict=True)}
    s = [mod.sin(x) for x in q]
    c = [mod.cos(x) for x in q]
    r1, r2, r3 = rotations(s, c, mod.Integer(0), mod.Integer(1), lambda x: -x)

    def addl(xs):
        return mod.Add(*xs)

    def mul2(a, b):
        return a * b

    m = matmul(matmul(r1, r2, addl, mul2), r3, addl, mul2)
    out = []
    for row in m:
        for entry in row:
            de = mod.expand(mod.diff(entry, t).subs(to_rates))
            out.append([de.coeff(u) for u in rates])
    return out


def check_dcm(peers: dict) -> None:
    """Every peer's 27 coefficients equal formac's at a random point."""
    rng = random.Random(1977)
    qv = [rng.uniform(-1, 1) for _ in range(3)]
    T = sym("T")
    vals = {impl(sym("Q", (i + 1,)), [T]): qv[i] for i in range(3)}
    ref = [[evaluate(x, vals) for x in r] for r in formac_dcm(True)]
    for r_rules, r_plain in zip(ref, formac_dcm(False), strict=True):
        for v, x in zip(r_rules, r_plain, strict=True):
            assert math.isclose(v, evaluate(x, vals), abs_tol=1e-12)
    for name, mod in peers.items():
        t = mod.Symbol("T")
        sub = {mod.Function(f"Q{i + 1}")(t): qv[i] for i in range(3)}
        for r_ref, r_peer in zip(ref, peer_dcm(mod), strict=True):
            for v, x in zip(r_ref, r_peer, strict=True):
                pv = float(x.subs(sub))
                assert math.isclose(v, pv, abs_tol=1e-12), (name, v, pv)


def bench_dcm(repeats: int, peers: dict) -> dict:
    check_dcm(peers)
    out = {"formac_chain_warm": batch_ms(lambda: formac_dcm(True), repeats, True),
           "formac_chain_cold": batch_ms(lambda: formac_dcm(True), repeats, False,
                                        _formac_fresh),
           "formac_nochain_cold": batch_ms(lambda: formac_dcm(False), repeats, False,
                                          _formac_fresh)}
    if "sympy" in peers:
        out["sympy_cold"] = batch_ms(lambda: peer_dcm(sympy), max(3, repeats // 5), False,
                                     clear_cache)
    if "symengine" in peers:
        out["symengine"] = batch_ms(lambda: peer_dcm(symengine), repeats, False)
    return out


# ---- report --------------------------------------------------------------------------

def fmt(x, width=10, digits=1) -> str:
    return f"{x:{width}.{digits}f}" if x is not None else f"{'-':>{width}}"


def print_report(res: dict, peers: dict) -> None:
    print(f"formac {formac.__version__} | Python {platform.python_version()} | "
          f"{platform.machine()} | sympy {res['versions'].get('sympy', '-')} | "
          f"symengine {res['versions'].get('symengine', '-')}")
    for name in ("sympy", "symengine"):
        if name not in peers:
            print(f"  ({name} not importable: its columns are skipped)")
    print("\n(a) paper steps, us per step (median of calls); sympy/formac: cold over cold")
    head = (f"{'step':38}{'formac':>9}{'formac':>9}{'sympy':>9}{'sympy':>9}{'symeng.':>9}"
            f"{'sympy/':>9}")
    print(head)
    print(f"{'':38}{'warm':>9}{'cold':>9}{'warm':>9}{'cold':>9}{'':>9}{'formac':>9}")
    for r in res["paper_steps"]:
        sp = r.get("sympy_cold_us")
        print(f"{r['step']:38}{fmt(r['formac_warm_us'], 9)}{fmt(r['formac_cold_us'], 9)}"
              f"{fmt(r.get('sympy_warm_us'), 9)}{fmt(sp, 9)}{fmt(r.get('symengine_us'), 9)}"
              f"{fmt(sp / r['formac_cold_us'] if sp else None, 9)}")
    print("\n(b) EXPAND((A+B+C+D+E)**k), ms (median)")
    print(f"{'k':>4}{'terms':>8}{'formac warm':>13}{'formac cold':>13}{'sympy cold':>12}"
          f"{'symengine':>11}{'sympy/formac':>14}")
    for r in res["expand"]:
        sp = r.get("sympy_cold", {}).get("median_ms")
        ratio = sp / r["formac_cold"]["median_ms"] if sp else None
        print(f"{r['k']:>4}{r['terms']:>8}{fmt(r['formac_warm']['median_ms'], 13, 2)}"
              f"{fmt(r['formac_cold']['median_ms'], 13, 2)}{fmt(sp, 12, 2)}"
              f"{fmt(r.get('symengine', {}).get('median_ms'), 11, 2)}{fmt(ratio, 14, 1)}")
    d = res["dcm"]
    print("\n(c) direction cosines R1*R2*R3: DERIV of 9 entries in T, EXPAND, 27 COEFFs, ms")
    for key, label in (("formac_chain_warm", "formac, CHAIN rules Q(i)->U(i), warm"),
                       ("formac_chain_cold", "formac, CHAIN rules Q(i)->U(i), cold"),
                       ("formac_nochain_cold", "formac, kernels Q(i)(1).(T), cold"),
                       ("sympy_cold", "sympy (diff, subs, expand, coeff), cold"),
                       ("symengine", "symengine (diff, subs, expand, coeff)")):
        if key in d:
            print(f"  {label:44}{fmt(d[key]['median_ms'], 10, 2)}")
    print("\n(e) targets")
    for t in res["targets"]:
        print(f"  {t['what']:58} {t['value']:>12} {'ok' if t['ok'] else 'MISSED'}")


def targets(res: dict) -> list[dict]:
    out = []
    worst = max(res["paper_steps"], key=lambda r: r["formac_cold_us"])
    worst_warm = max(res["paper_steps"], key=lambda r: r["formac_warm_us"])
    out.append({"what": f"slowest paper step, warm ({worst_warm['step']}) <= 20 us",
                "value": f"{worst_warm['formac_warm_us']:.1f} us",
                "ok": worst_warm["formac_warm_us"] <= 20})
    out.append({"what": f"slowest paper step, cold ({worst['step']}) <= 20 us",
                "value": f"{worst['formac_cold_us']:.1f} us",
                "ok": worst["formac_cold_us"] <= 20})
    k15 = next((r for r in res["expand"] if r["k"] == 15), None)
    if k15:
        for mode in ("cold", "warm"):
            ms = k15[f"formac_{mode}"]["median_ms"]
            out.append({"what": f"EXPAND k=15 ({k15['terms']} terms), formac {mode} <= 15 ms",
                        "value": f"{ms:.2f} ms", "ok": ms <= 15})
            if "sympy_cold" in k15:
                ratio = k15["sympy_cold"]["median_ms"] / ms
                out.append({"what": f"EXPAND k=15: SymPy (cold) / formac ({mode}) >= 60",
                            "value": f"{ratio:.0f}x", "ok": ratio >= 60})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats (a smoke run)")
    ap.add_argument("--no-peers", action="store_true", help="skip SymPy and SymEngine")
    ap.add_argument("--out", default=str(HERE / "results" / "kernel.json"))
    args = ap.parse_args(argv)
    peers = {}
    if not args.no_peers:
        if sympy is not None:
            peers["sympy"] = sympy
        if symengine is not None:
            peers["symengine"] = symengine
    calls, repeats = (300, 5) if args.quick else (3000, 25)
    # Objects that exist now (the modules, SymPy's import-time state) are moved out
    # of the collector's reach, so a full collection costs the same for formac
    # whether or not the peers were imported.
    gc.collect()
    gc.freeze()
    res = {"versions": {"formac": formac.__version__, "python": platform.python_version(),
                        **{n: m.__version__ for n, m in peers.items()}},
           "machine": {"platform": platform.platform(), "processor": platform.machine(),
                       "cpus": os.cpu_count(), "load_average_at_start": os.getloadavg()},
           "method": "median of per-call perf_counter times; warm: previous result alive "
                     "(SymPy: cache as left); cold: results dropped (SymPy: clear_cache() "
                     "before each call, untimed); gc enabled, import-time heap frozen"}
    res["paper_steps"] = bench_paper(calls, peers)
    res["expand"] = bench_expand((5, 10, 15), repeats, peers)
    res["dcm"] = bench_dcm(max(5, repeats // 2), peers)
    res["targets"] = targets(res)
    print_report(res, peers)
    out = Path(args.out)
    write_atomic(out, json.dumps(res, indent=2) + "\n", parents=True)
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

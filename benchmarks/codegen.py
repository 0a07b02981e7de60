"""Benchmark: code generation for the rotor's X(7,7) and Y(2).

For the 49 X(J,K) and Y(2) of Appendix B (parsed from ``appendix_b.f``, or
computed by running ``appendix_a.formac`` with ``--source appendix-a``):

* characters of the FORTRAN statements and operation counts (adds/subtracts,
  multiplies, divides, function calls, assignments), without and with CSE;
* when SymPy is importable, the same for ``sympy.cse`` + ``fcode`` on the same
  expressions.  SymPy's output is counted by reading it back into formac and
  counting it with formac's own counter, so both sides use one cost model
  (``sympy.count_ops`` is shown too);
* the time of one evaluation of X and Y from the generated numpy function on
  one state, and per state on a batch of 10**4 states, against SymPy
  ``lambdify(cse=True)`` in the same run.  All results are checked against
  each other numerically before any time is reported.

Targets: one state <= 15 us for X and Y together; batched <= 0.5 us
per state; CSE operation count <= SymPy's cse.  Prints a table and writes
``benchmarks/results/codegen.json``.

Usage::

    python benchmarks/codegen.py [--source appendix-b|appendix-a] [--no-sympy]
"""

from __future__ import annotations

import argparse
import io
import json
import platform
import re
import sys
import time
import timeit
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

import formac  # noqa: E402
from formac.numeric.files import write_atomic  # noqa: E402
from formac.numeric.routine import compile_function  # noqa: E402
from formac.printing import cse as cse_mod  # noqa: E402
from formac.printing import fortran  # noqa: E402
from formac.printing.infix import Renderer  # noqa: E402
from formac.printing.names import Namer  # noqa: E402

BATCH = 10_000


def paper_file(name: str) -> Path:
    """A file of the repository's ``examples/paper`` (Appendix A and B)."""
    return REPO / "examples" / "paper" / name


def appendix_b() -> list[tuple[str, str]]:
    """``(lhs, rhs)`` text of the 49 X(J,K) and Y(2) of appendix_b.f."""
    out = []
    for line in paper_file("appendix_b.f").read_text().splitlines():
        if line.strip() and line[0] not in "Cc*":
            lhs, rhs = line.split("=", 1)
            out.append((lhs.strip(), rhs.strip()))
    return out


def load(source: str) -> list[tuple[str, formac.Term]]:
    if source == "appendix-b":
        return [(lhs, formac.parse(rhs)) for lhs, rhs in appendix_b()]
    from formac.lang.interp import Interpreter
    from formac.lang.parser import parse_program

    it = Interpreter(printer="linear", out=io.StringIO())
    try:
        it.run(parse_program(paper_file("appendix_a.formac").read_text(), "appendix_a.formac"))
    finally:
        it.close()
    values = it.values()
    return [(lhs, values[lhs]) for lhs, _ in appendix_b()]


def best(fn, number: int, repeat: int = 7) -> float:
    """Seconds per call: the best of ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def formac_side(deck) -> dict:
    out = {}
    for cse in (False, True):
        t0 = time.perf_counter()
        cards = fortran.statements(deck, cse=cse)
        t1 = time.perf_counter()
        routine = compile_function(deck, cse=cse)
        t2 = time.perf_counter()
        out["cse" if cse else "plain"] = {
            "fortran_chars": len("\n".join(cards)),
            "fortran_cards": len(cards),
            "ops": routine.ops.as_dict(),
            "seconds_fortran": t1 - t0,
            "seconds_numpy": t2 - t1,
            "routine": routine,
        }
    return out


def counted(pairs) -> cse_mod.OpCount:
    """formac's operation count of ``(name, sympy expr)`` assignments."""
    d = fortran.dialect(Namer("fortran"))
    total = cse_mod.OpCount()
    for _, e in pairs:
        r = Renderer(d)
        r.tokens(formac.parse(str(e)))
        total = total + r.ops
        total.assigns += 1
    return total


def sympy_side(deck_text) -> dict | None:
    try:
        import sympy as sp
    except ImportError:
        return None

    def to_sympy(text):
        return sp.sympify(re.sub(r"\b([A-Z]+)\((\d+)\)", r"\1_\2", text))

    exprs = [to_sympy(str(t)) for _, t in deck_text]
    names = [re.sub(r"\((\d+)(?:,(\d+))?\)", lambda m: "_" + "_".join(g for g in m.groups() if g),
                    lhs) for lhs, _ in deck_text]
    t0 = time.perf_counter()
    repl, reduced = sp.cse(exprs)
    t1 = time.perf_counter()
    plain_code = "\n".join(sp.fcode(e, assign_to=n, standard=77) for n, e in zip(names, exprs,
                                                                                 strict=True))
    cse_pairs = [(str(s), e) for s, e in repl] + list(zip(names, reduced, strict=True))
    cse_code = "\n".join(sp.fcode(e, assign_to=n, standard=77) for n, e in cse_pairs)
    symbols = sorted(set().union(*(e.free_symbols for e in exprs)), key=str)
    t2 = time.perf_counter()
    fn = sp.lambdify(symbols, exprs, modules="numpy", cse=True)
    t3 = time.perf_counter()
    return {
        "version": sp.__version__,
        "plain": {"fortran_chars": len(plain_code), "ops": counted(zip(names, exprs,
                                                                       strict=True)).as_dict(),
                  "count_ops": int(sum(sp.count_ops(e) for e in exprs))},
        "cse": {"fortran_chars": len(cse_code), "ops": counted(cse_pairs).as_dict(),
                "count_ops": int(sum(sp.count_ops(e) for _, e in cse_pairs)),
                "temporaries": len(repl), "seconds_cse": t1 - t0},
        "seconds_lambdify": t3 - t2,
        "lambdified": fn,
        "symbols": [str(s) for s in symbols],
    }


def states(routine, n, rng):
    leaves = {t: rng.uniform(-1.0, 1.0, n) for v in routine.inputs for t in v.leaves.values()}
    return leaves


def timings(ours, theirs, deck) -> dict:
    rng = np.random.default_rng(1977)
    out = {}
    for key in ("plain", "cse"):
        routine = ours[key]["routine"]
        vals = states(routine, BATCH, rng)
        one = {t: float(a[0]) for t, a in vals.items()}
        args1 = routine.arguments(one)  # numpy arrays for array arguments, floats for scalars
        argsb = routine.arguments(vals)
        X1, Y1 = routine(*args1)
        Xb, _ = routine(*argsb)
        for k, (lhs, rhs) in enumerate(deck):  # check before timing
            ref = formac.evaluate(rhs, one, exact=False)
            got = X1.flat[k] if lhs[0] == "X" else Y1[1]
            assert abs(got - ref) <= 1e-12 * max(1.0, abs(ref)), (lhs, got, ref)
        assert np.allclose(Xb[..., 0], X1, rtol=1e-13, atol=1e-14)
        out[key] = {"one_state_us": best(lambda r=routine, a=args1: r(*a), 20000) * 1e6,
                    "batch_us_per_state": best(lambda r=routine, a=argsb: r(*a), 20) / BATCH * 1e6}
        if theirs is not None and key == "cse":
            fn = theirs["lambdified"]
            by_name = {str(t).replace("(", "_").replace(")", ""): t for t in vals}
            s1 = [one[by_name[s]] for s in theirs["symbols"]]
            sb = [vals[by_name[s]] for s in theirs["symbols"]]
            res = fn(*s1)
            assert np.allclose(np.array(res[:49], dtype=float).reshape(7, 7), X1, rtol=1e-12,
                               atol=1e-13)
            out["sympy_lambdify_cse"] = {
                "one_state_us": best(lambda f=fn, a=s1: f(*a), 20000) * 1e6,
                "batch_us_per_state": best(lambda f=fn, a=sb: f(*a), 20) / BATCH * 1e6,
            }
    return out


def table(ours, theirs, times) -> str:
    def row(label, d, extra=""):
        o = d["ops"]
        return (f"{label:<24}{d['fortran_chars']:>8}{o['adds']:>7}{o['mults']:>7}{o['divs']:>6}"
                f"{o['calls']:>7}{o['assigns']:>8}{o['operations']:>7}{extra}")

    lines = ["Rotor X(7,7) and Y(2): generated FORTRAN (statements) and operation counts",
             f"{'':<24}{'chars':>8}{'adds':>7}{'mults':>7}{'divs':>6}{'calls':>7}{'assigns':>8}"
             f"{'ops':>7}",
             row("formac, no CSE", ours["plain"]),
             row("formac, CSE (DAG)", ours["cse"])]
    if theirs is not None:
        lines.append(row("sympy fcode, no cse", theirs["plain"],
                         f"   (count_ops {theirs['plain']['count_ops']})"))
        lines.append(row("sympy cse + fcode", theirs["cse"],
                         f"   (count_ops {theirs['cse']['count_ops']})"))
    lines += ["", "Time of one evaluation of X and Y (best of 7)",
              f"{'':<24}{'one state, us':>16}{'batch 1e4, us/state':>22}"]
    for key, label in (("plain", "formac numpy, no CSE"), ("cse", "formac numpy, CSE"),
                       ("sympy_lambdify_cse", "sympy lambdify(cse)")):
        if key in times:
            t = times[key]
            lines.append(f"{label:<24}{t['one_state_us']:>16.2f}{t['batch_us_per_state']:>22.3f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", choices=["appendix-b", "appendix-a"], default="appendix-b")
    ap.add_argument("--no-sympy", action="store_true")
    ap.add_argument("--out", default=str(HERE / "results" / "codegen.json"))
    args = ap.parse_args(argv)
    deck = load(args.source)
    ours = formac_side(deck)
    theirs = None if args.no_sympy else sympy_side(deck)
    times = timings(ours, theirs, deck)
    print(table(ours, theirs, times))
    c_ops = ours["cse"]["ops"]["operations"]
    targets = {
        "one_state_le_15us": times["cse"]["one_state_us"] <= 15.0,
        "batch_le_0.5us_per_state": times["cse"]["batch_us_per_state"] <= 0.5,
    }
    if theirs is not None:
        targets["cse_ops_le_sympy"] = c_ops <= theirs["cse"]["ops"]["operations"]
    print("\ntargets: " + ", ".join(f"{k} {'OK' if v else 'MISSED'}" for k, v in targets.items()))
    result = {
        "source": args.source,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "formac": {k: {kk: vv for kk, vv in v.items() if kk != "routine"}
                   for k, v in ours.items()},
        "sympy": None if theirs is None else {k: v for k, v in theirs.items()
                                              if k not in ("lambdified", "symbols")},
        "times": times,
        "targets": targets,
    }
    out = Path(args.out)
    write_atomic(out, json.dumps(result, indent=2) + "\n", parents=True)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

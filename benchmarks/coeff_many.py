"""Prototype: what "the coefficients of many kernels in one pass" is worth.

The generator's programs take ``COEFF(XE(J), UD(K))`` for every K of a row,
``COEFF(VT, UD(S))`` for every speed of a velocity, and strip the UD's one
by one with ``COEFF(Y, UD(K), 0)``: each call reads the whole expanded sum.
This prototype, outside the kernel, stands in for a one-pass split: the
first COEFF of an expanded sum by a kernel of one family (here the elements ``UD(..)``)
splits the sum into the coefficients of every kernel of the family met
linearly and the rest, in one pass, and keeps the split; later calls on the
same sum read their coefficient off it, and the part free of a kernel
inherits the split (less that kernel) so that stripping the UD's one by one
no longer scans.  Anything else goes to formac's COEFF.

It runs a program with and without the prototype, interleaved, checks that
X and Y are the same terms, and prints the median CPU times.

Usage::

    python benchmarks/coeff_many.py [--chain 12] [--rounds 3] [--form abbreviated]
"""

from __future__ import annotations

import argparse
import gc
import importlib
import io
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from formac.core.canon import ONE, build_add  # noqa: E402
from formac.core.term import ADD, MUL, SYM, make, mark_expanded, sweep  # noqa: E402
from formac.lang import evaluate  # noqa: E402
from formac.lang.interp import run_script  # noqa: E402

coeff_mod = importlib.import_module("formac.ops.coeff")  # (formac.ops.coeff is the function)
FAMILY = "UD"
_splits: dict = {}


def _family(x) -> bool:
    return x.head is SYM and x.args[0] == FAMILY and bool(x.args[1])


def _split_all(t):
    """{kernel: {rest: c}} of the family's kernels met to the first power,
    and the rest {monomial: c}, of an expanded sum: one pass."""
    parts: dict = {}
    rest: dict = {}
    for x, c in t.args[1]:
        kern, other = None, None
        if _family(x):
            kern, other = x, ONE
        elif x.head is MUL:
            pairs = x.args[1]
            hits = [j for j, (b, e) in enumerate(pairs) if _family(b)]
            if len(hits) == 1 and pairs[hits[0]][1] == 1:
                j = hits[0]
                kern = pairs[j][0]
                left = pairs[:j] + pairs[j + 1:]
                other = (left[0][0] if len(left) == 1 and left[0][1] == 1
                         else make(MUL, (1, left)) if left else ONE)
            elif hits:
                return None  # a kernel squared or two of them: not this prototype's case
        if kern is None:
            rest[x] = c
        else:
            parts.setdefault(kern, []).append((other, c, x))
    return parts, rest


def coeff(t, k, n=None):
    e = 1 if n is None else n
    if not (t._xp and t.head is ADD and _family(k) and e in (0, 1)):
        return coeff_mod.coeff(t, k, n)
    split = _splits.get(t)
    if split is None:
        split = _split_all(t)
        if split is None:
            return coeff_mod.coeff(t, k, n)
        _splits[t] = split
    parts, rest = split
    if e == 1:
        d = {other: c for other, c, _ in parts.get(k, ())}
        const = d.pop(ONE, 0)
        r = build_add(const, d)
    else:
        d = dict(rest)
        for kern, p in parts.items():
            if kern is not k:
                d.update((x, c) for _, c, x in p)
        r = build_add(t.args[0], d)
        if r.head is ADD:
            _splits[r] = ({kern: p for kern, p in parts.items() if kern is not k}, rest)
    mark_expanded(r)
    return r


def run(text: str) -> tuple[float, dict]:
    sweep()
    gc.collect()
    c0 = time.process_time()
    spec = run_script(text, "kane_model.formac", out=io.StringIO()).model_spec()
    return time.process_time() - c0, {**spec.x, **{("Y", i): v for i, v in spec.y.items()}}


def main(argv=None) -> int:
    from rotor_example import kane

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--chain", type=int, default=12)
    ap.add_argument("--form", default="abbreviated", choices=kane.FORMS)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    text = kane.program(kane.universal_chain(args.chain), form=args.form)
    plain, fast = [], []
    for _ in range(args.rounds):
        evaluate.coeff = coeff_mod.coeff
        t, ref = run(text)
        plain.append(t)
        evaluate.coeff = coeff
        _splits.clear()
        t, got = run(text)
        fast.append(t)
        evaluate.coeff = coeff_mod.coeff
        if got != ref:
            print("the prototype changed X or Y")
            return 1
    a, b = statistics.median(plain), statistics.median(fast)
    print(f"chain n={args.chain} {args.form}: COEFF {a:.3f} s, one-pass split {b:.3f} s "
          f"CPU (median of {args.rounds}): {a / b:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Printed output does not depend on the process: not on ``PYTHONHASHSEED``,
not on memory addresses.

A fixed workload (building, EXPAND, COEFF, DERIV with CHAIN rules, REPLACE,
printing, and the terms' digests) runs in fresh interpreters with
``PYTHONHASHSEED`` 0..5; their standard outputs must be byte-identical.  The
workload is chosen to touch every place an order is decided: a sum of many
atoms built in a shuffled order, with names whose string hashes differ from
run to run; products and sums whose members are compound (functions of sums,
powers of sums, implicit functions), which are ordered by structural digests;
and subscripted names.
"""

from __future__ import annotations

import textwrap

import pytest

from tests.conftest import assert_same_for_every_hash_seed

SEEDS = range(6)

WORKLOAD = textwrap.dedent("""
    import random
    from formac import *
    from formac.core.canon import add_seq, mul_seq

    rng = random.Random(1977)
    names = [p + str(i) for p in ("A", "MR", "CQ", "ZETA", "RHO_", "B") for i in range(40)]
    rng.shuffle(names)
    atoms = [sym(n) for n in names]
    print(add_seq(atoms))
    print(add_seq(atoms[i] * atoms[-1 - i] for i in range(60)))

    subs = [sym("X", (i, j)) for i in range(1, 4) for j in range(1, 4)]
    rng.shuffle(subs)
    print(mul_seq(subs) + add_seq(subs))

    a, b, c, d = atoms[:4]
    mixed = [fn("SIN", a + b), fn("COS", a * b), fn("SIN", c - d), fn("EXP", a + c),
             (a + b)**3, (c + d)**2, (a + d)**-1, fn("COS", (a + b) * (c + d))]
    rng.shuffle(mixed)
    print(add_seq(mixed))
    print(mul_seq(mixed))
    print(expand(mul_seq(mixed[:4])))

    # the rotation product of the paper's kinematics, with implicit functions
    T = sym("T")
    q = [impl(sym("Q", (i,)), [T]) for i in (1, 2, 3)]
    s = [fn("SIN", x) for x in q]
    k = [fn("COS", x) for x in q]
    r = [k[0] * k[1] - s[0] * s[1] * k[2], s[0] * k[2] + k[0] * s[1] * s[2], s[1] * s[2]]
    rules = ChainRules()
    for i in range(3):
        rules.declare(sym("Q", (i + 1,)), sym("U", (i + 1,)))
    for e in r:
        de = expand(deriv(e, T, rules=rules))
        print(de)
        for i in range(3):
            print(coeff(de, sym("U", (i + 1,))))
        print(coeff(expand(deriv(e, T)), impl(sym("Q", (1,)), [T], (1,))))
        print(replace(de, s[0], sym("S1"), k[0], sym("C1")))

    # DIFF(S) = CHAIN(C*Q(1).(T)) on atoms, REPLACE by divisibility
    cq, sq, qq = sym("CQ"), sym("SQ"), impl(sym("Q"), [T])
    rules = ChainRules()
    rules.declare(sq, cq * impl(sym("Q"), [T], (1,)))
    rules.declare(cq, -sq * impl(sym("Q"), [T], (1,)))
    w = expand((cq + sq)**5 * (a + cq)**2)
    print(deriv(w, T, rules=rules))
    print(replace(w, cq**2, 1 - sq**2))

    # parse of printed text, and the digests themselves
    text = str(add_seq(mixed) * T + fn("SIN", qq))
    print(parse(text) is parse(text), text == str(parse(text)))
    print([t.digest for t in mixed + atoms[:10] + subs])
""")


@pytest.mark.slow
def test_output_is_the_same_for_every_hash_seed():
    first = assert_same_for_every_hash_seed(WORKLOAD, SEEDS)
    assert len(first.splitlines()) > 20

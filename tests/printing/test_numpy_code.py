"""The numpy printer's text: plain numpy, its names, its errors.  (The code
it writes is compiled and checked against EVAL in tests/numeric/test_routine.py.)"""

from __future__ import annotations

import re

import pytest

from formac import NoRuleError, parse, sym
from formac.printing import numpy_code


def test_source_is_plain_numpy():
    src = numpy_code.function_source([("Z", parse("SIN(A)**2+SQRT(B)+A**(1/3)+Q(1).(T)/C(2)"))],
                                     name="f")
    assert "np.sin(A)**2" in src and "np.sqrt(B)" in src and "np.power(A, 1/3)" in src
    assert "QD1T/C_2" in src and "C_2 = C[1]" in src
    assert "# Operation count with CSE:" in src and "return (Z,)" in src
    compile(src, "<test>", "exec")


def test_unknown_function_is_an_error(unknown_function):
    with pytest.raises(NoRuleError, match="FOO"):
        numpy_code.function_source([("Z", unknown_function)])


def test_python_names():
    with pytest.raises(NoRuleError, match="reserved"):
        numpy_code.function_source([("Z", sym("lambda") + 1)])
    with pytest.raises(NoRuleError, match="both"):
        numpy_code.function_source([("Z", sym("B_1") + sym("B", (1,)))])


@pytest.mark.slow
def test_a_sum_of_thousands_of_terms_is_accumulated_and_compiles(monkeypatch):
    """5,000 terms in one expression exceed the depth Python's compiler can
    nest; the printer accumulates them 200 at a time, the same value."""
    n = 5000
    text = "3/4" + "".join(f"{'-' if k % 3 else '+'}{k}*A*B({k})" for k in range(1, n + 1))
    t = parse(text)
    b = [((k * 7919) % 1000) / 997.0 for k in range(1, n + 1)]
    want = 0.75 + sum((-1 if k % 3 else 1) * k * 1.25 * b[k - 1] for k in range(1, n + 1))
    src = numpy_code.function_source([("Z", t)], name="f")
    chunks = -(-(n + 1) // numpy_code.TERMS)  # the constant and the n terms
    assert src.count("    Z = (Z") + src.count("    Z = Z") == chunks - 1
    ns: dict = {}
    exec(compile(src, "<test>", "exec"), ns)
    (z,) = ns["f"](1.25, b)
    assert z == pytest.approx(want, rel=1e-12)
    # the operations counted are those of the sum in one statement (which
    # Python cannot compile), but for the statements
    def counts(text):
        return [line.split(", 0 function calls")[0] for line in text.splitlines()
                if "adds/subtracts" in line]

    monkeypatch.setattr(numpy_code, "TERMS", 10 * n)
    whole = numpy_code.function_source([("Z", t)], name="f")
    monkeypatch.undo()
    assert counts(src) == counts(whole) and counts(src)[0].startswith(f"    #   {n} adds")
    assert "    Z = (Z" not in whole and "Z = Z" not in whole
    from formac.printing.numpy_code import Function, Result, module

    mod = module([Function("g", ("a", "b"), (Result("Z", (), {(): t}),))],
                 {sym("A"): "a", **{sym("B", (k,)): f"b[{k - 1}]" for k in range(1, n + 1)}})
    ns = {}
    exec(compile(mod.source, "<module>", "exec"), ns)
    assert ns["g"](1.25, b)[0] == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize(("n", "sign"), [(200, "+"), (201, "+"), (201, "-"), (401, "-")])
def test_the_statements_of_a_sum_hold_at_most_200_terms(n, sign):
    """A1 ... An, one token each: up to 200 terms stay one statement; 201 are
    200 then ``Z = Z+...`` with the one left over, 401 are 200, 200 and 1.
    Each name is read once, and the statements add up to the sum."""
    names = [f"A{k}" for k in range(1, n + 1)]
    t = parse("".join(f"{sign}{a}" for a in names))
    src = numpy_code.function_source([("Z", t)], name="f")
    body: list = []  # the statements, a wrapped one joined
    for line in src.splitlines():
        if line.startswith("    Z = "):
            body.append(line)
        elif body and line.startswith(" " * 8) and body[-1].count("(") > body[-1].count(")"):
            body[-1] += line.strip()
    want = -(-n // 200)
    assert len(body) == want
    assert all(re.match(rf"    Z = \(?Z\{sign}", line) for line in body[1:])
    terms = [re.findall(r"A\d+", line) for line in body]
    assert [len(x) for x in terms] == [200] * (want - 1) + [n - 200 * (want - 1)]
    assert sorted(a for x in terms for a in x) == sorted(names)
    ns: dict = {}
    exec(compile(src, "<test>", "exec"), ns)
    (z,) = ns["f"](**{a: k / 7 for k, a in enumerate(names, 1)})
    total = n * (n + 1) / 14  # the sum of k/7, k = 1..n
    assert z == pytest.approx(total if sign == "+" else -total, rel=1e-13)

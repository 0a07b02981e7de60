"""Helpers for the code-generation tests: the Appendix B deck, compilers, and
the rounding-error scale used to compare floating-point results."""

from __future__ import annotations

import math
from functools import lru_cache

import formac
from formac.core.graph import postorder
from tests.conftest import appendix_b_statements, installed


@lru_cache(maxsize=1)
def rotor_assignments() -> tuple:
    """The 49 X(J,K) and Y(2) of appendix_b.f, parsed: ``((lhs, Term), ...)``."""
    return tuple((lhs, formac.parse(rhs)) for lhs, rhs in appendix_b_statements())


@lru_cache(maxsize=1)
def long_sum():
    """An expanded polynomial of 330 terms: about 5000 characters, so its
    statement needs more than 19 continuation cards."""
    return formac.expand(formac.parse("(B(1)+B(2)+B(3)+R(1)+R(2)+R(3)+CQ+SQ)**4"))


@lru_cache(maxsize=1)
def two_long_terms():
    """``MR*S1+MB*S2``, two expanded cubes of 84 terms: each product needs
    more than 19 continuation cards."""
    def cube(x):
        return formac.expand(formac.parse(f"(B(1)+B(2)+B(3)+R(1)+R(2)+R(3)+{x})**3"))

    return formac.parse("MR") * cube("CQ") + formac.parse("MB") * cube("SQ")


def compiler(name: str) -> str:
    """Path of ``name`` (gfortran, gcc); fails in CI (``CI=true``), where .ci/run
    installs it, and skips with the reason elsewhere."""
    return installed(name, f"apt-get install {name}; the generated code is not compiled")


def magnitude(t, values) -> float:
    """The scale of the rounding error of a float evaluation of ``t``: the value
    computed with every sum's terms taken by absolute value, so cancellation
    does not hide it.  A difference of two float evaluations of ``t`` in a
    different order is a small multiple of ``eps * magnitude``."""
    vals = {(formac.parse(k) if isinstance(k, str) else k): v for k, v in values.items()}
    val: dict = {}
    mag: dict = {}
    for node in postorder(t):
        h = node.head
        a = node.args
        if h == "NUM":
            v = float(a[0])
            m = abs(v)
        elif h in ("SYM", "IMPL"):
            v = float(vals.get(node, 0.0))  # 0: the argument T of Q.(T)
            m = abs(v)
        elif h == "ADD":
            v = float(a[0]) + sum(float(c) * val[x] for x, c in a[1])
            m = abs(float(a[0])) + sum(abs(float(c)) * mag[x] for x, c in a[1])
        elif h == "MUL":
            v = float(a[0])
            m = abs(float(a[0]))
            for b, e in a[1]:
                e = float(e)
                v *= val[b] ** e
                if e > 0:
                    m *= mag[b] ** e
                else:  # 1/b: relative error of b, times |b|**e
                    m *= abs(val[b]) ** e * max(1.0, mag[b] / abs(val[b]))
        else:
            v = formac.evaluate(node, vals, exact=False)
            m = abs(v) + 1.0
            for c in (a[1:] if h == "FN" else a):
                if c in mag:
                    m *= max(1.0, mag[c] / max(abs(val[c]), 1e-300))
        val[node] = v
        mag[node] = m
    return mag[t]


def assert_close(got, want, scale, rtol, what=""):
    """``|got - want| <= rtol * max(|want|, scale)``."""
    tol = rtol * max(abs(want), scale)
    assert math.isfinite(got) and abs(got - want) <= tol, (
        f"{what}: got {got!r}, want {want!r} (|diff| {abs(got - want):.3g} > {tol:.3g})"
    )

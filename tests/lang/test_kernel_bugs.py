"""Kernel bugs met through scripts, kept visible until the kernel is fixed.

Each test states the behaviour the language needs; ``xfail(strict=True)``
makes the suite fail as soon as the kernel is fixed, so the marker gets
removed then (reported to the kernel's owner with these reproducers).
"""

from __future__ import annotations

import io
import os
import subprocess
import sys

import pytest

import formac
from formac.errors import FormacError
from formac.lang.interp import run_script


@pytest.mark.xfail(strict=True, reason="kernel: float overflow in power() raises OverflowError")
def test_float_overflow_is_a_formac_error():
    with pytest.raises(FormacError):
        run_script("LET(A = 2.0**10000);", "s", out=io.StringIO())


@pytest.mark.xfail(strict=True, reason="kernel: 1E308*10.0 gives NUM(inf), printed 'inf', "
                                       "which parses back as the atom inf")
def test_float_infinity_does_not_escape():
    try:
        t = formac.parse("1E308*10.0")
    except FormacError:
        return
    assert formac.parse(formac.linear(t)) is t


def _digest(seed: str) -> str:
    code = "import formac; print(formac.parse('A+B').digest)"
    env = {**os.environ, "PYTHONHASHSEED": seed}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, check=True).stdout


def test_term_digests_are_the_same_in_every_process():
    # was a kernel bug (hash(None) in make()); fixed in 379e295, kept as a guard
    assert len({_digest(s) for s in ("0", "1", "2")}) == 1


@pytest.mark.xfail(strict=True, reason="kernel: mul_seq keeps (A**N)*(A**N) as (A**N)**2 while "
                                       "power() gives A**(2*N), so parse(str(e)) is not e")
def test_product_of_equal_powers_is_canonical():
    x = formac.parse("A**N")
    assert x * x is x**2
    z = formac.parse("(A*B)**(1/2)")
    assert formac.parse(formac.linear(z * z)) is z * z

"""Kernel bugs first met through scripts (now fixed), kept as regression tests."""

from __future__ import annotations

import io
import os
import subprocess
import sys

import pytest

import formac
from formac.errors import FormacError
from formac.lang.interp import run_script


def test_float_overflow_is_a_formac_error():
    with pytest.raises(FormacError):
        run_script("LET(A = 2.0**10000);", "s", out=io.StringIO())
    with pytest.raises(FormacError):
        run_script("LET(A = EXP(1.0)**1000.0);", "s", out=io.StringIO())


def test_huge_exact_power_is_an_error_not_a_hang():
    with pytest.raises(FormacError, match="bits"):
        run_script("LET(A = 9**9**9);", "s", out=io.StringIO())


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


def test_product_of_equal_powers_is_canonical():
    x = formac.parse("A**N")
    assert x * x is x**2
    z = formac.parse("(A*B)**(1/2)")
    assert formac.parse(formac.linear(z * z)) is z * z

"""The generator's one-rotor gyrostat is the rotor example.

``rotor_example/rotor.formac`` is the port of the paper's Appendix A program;
the generator writes its own program for a gyrostat with one rotor about b1
(``kane.PAPER``).  Run both through formac: every entry of ``X`` and ``Y``
must be the same term, once the generator's per-rotor names (``MR(1)``,
``RHO(1,J)``, ``SQ(1)``, ...) are renamed to the rotor's (``MR``, ``RHO(J)``,
``SQ``, ...).  The rotor example leaves ``Y`` as ``REPLACE`` gives it; the
generator's explicit form writes ``Y`` out, so ``Y`` is compared with the
rotor's ``Y`` expanded.  The terms are compared as formac terms: the same
monomials with the same coefficients, not merely equal numbers.
"""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from formac import expand, parse, replace
from formac.lang.interp import run_script
from rotor_example import kane

ROTOR = Path(kane.__file__).with_name("rotor.formac")
LABELS = [f"X({j},{k})" for j in range(1, 8) for k in range(1, 8)] + [f"Y({j})"
                                                                       for j in range(1, 8)]
#: the generator's names of the one rotor, and the rotor example's
RENAME = [("MR(1)", "MR"), ("SQ(1)", "SQ"), ("CQ(1)", "CQ")] + [
    (f"{a}(1,{j})", f"{a}({j})") for a in ("RHO", "B", "R") for j in (1, 2, 3)]


def _values(text: str, source: str) -> dict:
    return run_script(text, source, printer="linear", out=io.StringIO()).values()


@pytest.fixture(scope="module")
def rotor():
    return _values(ROTOR.read_text(), "rotor.formac")


def _renamed(term):
    for old, new in RENAME:
        term = replace(term, parse(old), parse(new))
    return term


def test_one_rotor_gyrostat_is_the_rotor_example_entry_by_entry(rotor):
    generated = _values(kane.program(kane.PAPER, form="explicit"), "paper_gyrostat.formac")
    expected = {label: expand(rotor[label]) if label[0] == "Y" else rotor[label]
                for label in LABELS}
    different = [(label, str(expected[label]), str(_renamed(generated[label])))
                 for label in LABELS if _renamed(generated[label]) != expected[label]]
    assert not different, different[:3]
    # the comparison has something to compare: the paper's X(1,1) and a Y
    # with the rotor's mass and its offset in it
    assert str(rotor["X(1,1)"]).count("MR") >= 1 and "CQ" in str(rotor["X(2,2)"])
    assert str(rotor["X(5,5)"]) == "-MB-MR"
    assert "R(3)" in str(rotor["Y(2)"])


def test_the_renaming_is_needed_and_complete(rotor):
    """Without the renaming the entries differ (the comparison is not vacuous),
    and after it no per-rotor name is left."""
    generated = _values(kane.program(kane.PAPER, form="explicit"), "paper_gyrostat.formac")
    assert generated["X(5,5)"] != rotor["X(5,5)"]
    for label in LABELS:
        text = str(_renamed(generated[label]))
        assert "(1," not in text and "MR(1)" not in text and "Q(1)" not in text, (label, text)

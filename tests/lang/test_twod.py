"""The 2-D PRINT_OUT layout (formac.printing.twod).

Besides golden files, the layout is checked by *reading it back*: a small,
independent reader in this file turns the raised exponents and the blanks of
implied multiplication back into one-line text, and ``formac.parse`` of that
text must be the very term that was printed.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import formac
from formac.lang.interp import run_script
from formac.printing.twod import render
from tests.conftest import assert_same_for_every_hash_seed, paper_file

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "scripts" / "golden"


# -- an independent reader of the 2-D layout ------------------------------------------
def _first(line: str) -> int:
    return len(line) - len(line.lstrip(" "))


def _is_raised(line: str, below: str) -> bool:
    """A line of exponents: every character over a blank of the line below,
    and starting to the right of it."""
    if not line.strip() or _first(line) <= _first(below):
        return False
    return all(c == " " or k >= len(below) or below[k] == " " for k, c in enumerate(line))


def _merge(raised: str, main: str) -> str:
    """One main line with its exponents put back as ``**(e)`` or ``(orders)``."""
    out = []
    k = 0
    while k < len(main) or k < len(raised):
        if k < len(raised) and raised[k] != " ":
            j = k
            while j < len(raised) and raised[j] != " ":
                j += 1
            sup = raised[k:j]
            rest = main[j:].lstrip(" ") if j < len(main) else ""
            out.append(sup if sup.startswith("(") and rest.startswith(".(") else f"**({sup})")
            # the main line holds blanks under the exponent
            k = j
            continue
        if k < len(main):
            out.append(main[k])
        k += 1
    return "".join(out).rstrip()


def read_2d(lines: list[str]) -> tuple[str | None, str]:
    """(label, one-line text) of rendered lines."""
    merged = []
    i = 0
    while i < len(lines):
        if i + 1 < len(lines) and _is_raised(lines[i], lines[i + 1]):
            merged.append(_merge(lines[i], lines[i + 1]))
            i += 2
        else:
            merged.append(lines[i].rstrip())
            i += 1
    text = " ".join(m.strip() for m in merged)
    label = None
    m = re.match(r"^([A-Z][A-Z0-9_]*(?:\([0-9,]+\))?) = (.*)$", text)
    if m:
        label, text = m.groups()
    text = text.replace(" + ", "+").replace(" - ", "-")
    text = re.sub(r"(?<![A-Za-z0-9_.])(\d+)(?=[A-Z(])", r"\1*", text)  # 3A -> 3*A
    return label, text.replace(" ", "*")


@pytest.fixture(scope="module")
def appendix_values():
    src = paper_file("appendix_a.formac").read_text()
    it = run_script(src, "appendix_a.formac", printer="linear", out=io.StringIO())
    return it.values()


# -- golden ---------------------------------------------------------------------------
def _golden_blocks():
    blocks = {}
    name = None
    for line in (GOLDEN / "appendix_a_2d.txt").read_text().splitlines():
        if line.startswith("--- "):
            _, lhs, _, width = line.split()
            name = (lhs, int(width))
            blocks[name] = []
        else:
            blocks[name].append(line)
    return blocks


BLOCKS = _golden_blocks()


@pytest.mark.parametrize("key", list(BLOCKS), ids=[f"{k[0]}-w{k[1]}" for k in BLOCKS])
def test_golden_appendix_entries(appendix_values, key):
    lhs, width = key
    assert render(lhs, appendix_values[lhs], width) == BLOCKS[key]


def test_the_paper_x7_line():
    # Levinson: PRINT_OUT(X7) "produces the printed line X7 = QDOT + ST D + CT D T"
    # (same words, in formac's canonical order)
    assert render("X7", formac.parse("QDOT+ST*D+CT*D*T")) == ["X7 = CT D T + D ST + QDOT"]


def test_exponents_are_raised_over_their_base():
    assert render("X2", formac.parse("C*A**3 + 3*C*A**2*B")) == [
        "       2        3",
        "X2 = 3A  B C + A  C",
    ]


def test_derivative_order_is_raised_like_the_paper():
    # the paper prints X5 = D T COS (T) + D SIN (T) + Q^(1).(T)
    assert render("X5", formac.parse("D*T*COS(T)+D*SIN(T)+Q(1).(T)")) == [
        "                              (1)",
        "X5 = D T COS(T) + D SIN(T) + Q   .(T)",
    ]


def test_denominators_and_rationals():
    assert render(None, formac.parse("3*A/(4*B**2)")) == ["       2", "3A/(4 B )"]
    assert render(None, formac.parse("-A/2 + 1")) == ["1 - A/2"]


def test_atomized_value_is_a_null_string():
    assert render("X7", None) == ["X7 ="]


# -- reading the layout back ---------------------------------------------------------
def test_reader_round_trip_on_appendix_values(appendix_values):
    for lhs, value in appendix_values.items():
        for width in (30, 72, 132):
            lines = render(lhs, value, width)
            label, text = read_2d(lines)
            assert label == lhs
            assert formac.parse(text) is value, (lhs, width)


def test_lines_fit_the_width(appendix_values):
    for lhs, value in appendix_values.items():
        for width in (30, 50, 72):
            assert all(len(line) <= width for line in render(lhs, value, width)), (lhs, width)


def test_breaks_only_between_terms_when_terms_fit(appendix_values):
    # at width 72 every E/X/Y entry breaks only before a '+' or '-' of a sum
    for lhs, value in appendix_values.items():
        lines = render(lhs, value, 72)
        mains = [ln for k, ln in enumerate(lines)
                 if not (k + 1 < len(lines) and _is_raised(ln, lines[k + 1]))]
        for cont in mains[1:]:
            assert cont.lstrip()[:2] in ("+ ", "- "), (lhs, cont)


def test_deep_terms_render_without_recursion():
    import sys

    limit = sys.getrecursionlimit()
    deep = formac.parse("SIN(" * 3000 + "X" + ")" * 3000)
    nested = formac.parse("(X+" * 3000 + "Y" + ")*Z" * 3000)
    try:
        sys.setrecursionlimit(500)
        lines = render("A", deep, 72)
        assert lines == ["A = " + "SIN(" * 3000 + "X" + ")" * 3000]  # no break in arguments
        label, text = read_2d(render("B", nested, 72))
        assert label == "B"
    finally:
        sys.setrecursionlimit(limit)
    assert formac.parse(text) is nested


_APPENDIX_2D = """
import io
from formac.lang.interp import run_script
from formac.printing.twod import render
from tests.conftest import paper_file
it = run_script(paper_file("appendix_a.formac").read_text(), "appendix_a.formac",
                printer="linear", out=io.StringIO())
for width in (72, 40):
    for k, v in it.values().items():
        print("\\n".join(render(k, v, width=width)))
"""


@pytest.mark.slow
def test_output_is_the_same_every_time(appendix_values):
    # the layout of every Appendix A value at two widths, the same bytes in fresh
    # processes whatever PYTHONHASHSEED, and the same as in this one
    out = assert_same_for_every_hash_seed(_APPENDIX_2D).decode()
    here = "".join("\n".join(render(k, v, width=width)) + "\n"
                   for width in (72, 40) for k, v in appendix_values.items())
    assert out == here
    assert len(appendix_values) == 63


_ATOMS = ["A", "B", "CQ", "X(1)", "R(2)", "SIN(A)", "COS(Q.(T))", "Q.(T)", "Q(1).(T)",
          "U(3)(1).(T)", "EXP(A+B)"]


@st.composite
def _terms(draw):
    """Random terms built with the kernel's operators (sums, products, powers)."""
    pool = [formac.parse(a) for a in _ATOMS] + [formac.num(draw(st.integers(-9, 9)))]
    for _ in range(draw(st.integers(1, 12))):
        a = draw(st.sampled_from(pool))
        b = draw(st.sampled_from(pool))
        op = draw(st.sampled_from("+-*/^"))
        try:
            if op == "+":
                t = a + b
            elif op == "-":
                t = a - b
            elif op == "*":
                t = a * b
            elif op == "/":
                t = a / b
            else:
                t = a ** draw(st.sampled_from([2, 3, -1, formac.parse("N"),
                                               formac.parse("1/2")]))
        except formac.FormacError:
            continue
        pool.append(t)
    return pool[-1]


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(_terms(), st.integers(20, 100))
def test_reader_round_trip_on_random_terms(t, width):
    lines = render("Z", t, width)
    label, text = read_2d(lines)
    assert label == "Z"
    # the 2-D form reads back as the one-line form does (the kernel does not
    # always give parse(linear(t)) is t: see test_kernel_bugs.py)
    assert formac.parse(text) is formac.parse(formac.linear(t))

r"""The LaTeX printer (formac.printing.latex).

No LaTeX is installed where the tests run, so the output is checked three
ways: the notation of each head written out by hand; a round trip through
an independent reader of that notation (``tests/printing/latex_reader.py``)
for random terms of every head and shape, for broken displays and for whole
documents (``read(latex(t)) is t``); and the structure TeX needs (balanced
braces, ``\left``/``\right`` paired within each row of a display, matched
environments, row breaks only inside ``align*``).
"""

from __future__ import annotations

import io
import math
import re
from fractions import Fraction

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import formac
from formac import NoRuleError, fn, impl, num, parse, power, sym
from formac.core.functions import FUNCTIONS as KERNEL_FUNCTIONS
from formac.core.functions import FunctionSpec
from formac.lang.interp import Interpreter
from formac.lang.parser import parse_program
from formac.printing.emit import emit
from formac.printing.latex import FUNCTIONS, GREEK, MAX_NESTING, block, document, latex
from tests.conftest import paper_file
from tests.ops.test_properties import ANY_TERM
from tests.printing.helpers import rotor_assignments
from tests.printing.latex_reader import BLOCK, read, read_blocks, split_rows


# -- the notation, by hand --------------------------------------------------------------
@pytest.mark.parametrize(("text", "tex"), [
    ("A", "A"),
    ("MR", r"\mathit{MR}"),
    ("X(1,2)", "X_{1,2}"),
    ("BETA(1)", r"\beta_{1}"),
    ("RHO_1", r"\mathit{RHO\_1}"),
    ("-7", "-7"),
    ("2/3", r"\frac{2}{3}"),
    ("1.5E-7", r"1.5\times 10^{-7}"),
    ("2.0*A", r"2.0\,A"),
    ("A*B**2", r"A\,B^{2}"),
    ("2*A/(3*B)", r"\frac{2\,A}{3\,B}"),
    ("-(A+B)/C", r"-\frac{A + B}{C}"),
    ("2*(A+B)/C", r"\frac{2\,(A + B)}{C}"),
    ("A*(B+C)", r"A\,(B + C)"),
    ("(A+B)**3", r"\left(A + B\right)^{3}"),
    ("A**(1/2)", r"\sqrt{A}"),  # SQRT(A) is that power: one form, a square root
    ("A**(1/3)", "A^{1/3}"),
    ("(A*B)**(1/3)", r"\left(A\,B\right)^{1/3}"),
    ("1/SQRT(X)", r"\frac{1}{\sqrt{X}}"),
    ("(A*B)**(1/2)", r"\sqrt{A\,B}"),
    ("A**N", "A^{N}"),
    ("3*2**X", r"3\cdot 2^{X}"),
    ("SIN(Q.(T))**2", r"\sin^{2}\left(Q\left(T\right)\right)"),
    ("LOG(X)", r"\ln\left(X\right)"),
    ("SQRT(A+B)", r"\sqrt{A + B}"),
    ("ABS(A)", r"\left|A\right|"),
    ("ATAN2(Y, 2*X)", r"\operatorname{atan2}\left(Y, 2\,X\right)"),
    ("ATAN2(B, A)**2", r"\operatorname{atan2}^{2}\left(B, A\right)"),
    ("Q.(T)", r"Q\left(T\right)"),
    ("Q(1).(T)", r"\frac{\mathrm{d} Q}{\mathrm{d} T}"),
    ("Q(2).(T)", r"\frac{\mathrm{d}^{2} Q}{\mathrm{d} T^{2}}"),
    ("U(3)(1).(T)", r"\frac{\mathrm{d} U_{3}}{\mathrm{d} T}"),
    ("F(1,2).(X,Y)", r"\frac{\partial^{3} F}{\partial X\,\partial Y^{2}}\left(X, Y\right)"),
    ("Q(1).(T**2)", r"\partial^{(1)} Q\left(T^{2}\right)"),
    ("Q(1).(T)**2", r"\left(\frac{\mathrm{d} Q}{\mathrm{d} T}\right)^{2}"),
])
def test_notation(text, tex):
    t = parse(text)
    assert latex(t) == tex
    assert read(tex) is t


def test_every_kernel_function_has_a_row():
    assert set(FUNCTIONS) == set(KERNEL_FUNCTIONS)
    a, others = sym("A"), [sym("B"), sym("C")]
    for name, spec in KERNEL_FUNCTIONS.items():
        rest = others[:spec.nargs - 1]  # the arguments after the first
        for t in (fn(name, a + 1, *rest), power(fn(name, a, *rest), 3),
                  power(fn(name, a, *rest), num(Fraction(1, 2)))):
            assert read(latex(t)) is t, name


def test_a_function_without_a_row_is_a_named_error(monkeypatch):
    # FOO is put in the kernel's function registry for this test only (so that
    # FOO(A) is a canonical term), without a row of the LaTeX printer
    monkeypatch.setitem(KERNEL_FUNCTIONS, "FOO",
                        FunctionSpec("FOO", 1, None, lambda v: None, abs))
    with pytest.raises(NoRuleError, match="no LaTeX form for the function FOO"):
        latex(fn("FOO", sym("A")))


def test_a_term_too_deep_for_tex_is_a_named_error():
    t = sym("A")
    for _ in range(MAX_NESTING + 5):
        t = fn("SIN", t + 1)
    with pytest.raises(NoRuleError, match="nested more than"):
        latex(t)


def test_overrides_name_the_leaves():
    assert latex(parse("W(1)*Q"), overrides={sym("W", (1,)): r"\omega_{x}"}) == \
        r"Q\,\omega_{x}"


# -- round trips of random terms --------------------------------------------------------
NAMES = [sym(n) for n in ("A", "B", "x", "MR", "CQ", "RHO_2", "A#B", "Z9")] + [
    sym(n.upper()) for n in ("alpha", "beta", "theta", "omega")] + [
    sym("X", (1, 2)), sym("BETA", (3,)), sym("U", (0,)), sym("Q", (1, 2, 3))]


@st.composite
def _every_shape(draw, depth: int = 3):
    try:
        return draw(_shape(depth))
    except formac.FormacError:  # a float overflow, a zero divisor, a domain error
        return sym("A")


@st.composite
def _shape(draw, depth: int = 3):
    """Terms with every head the printer has a rule for: names of every kind
    (one letter, longer, Greek, escaped characters, subscripts), numbers
    (integers, fractions, floats with and without exponents), every kernel
    function with its number of arguments, implicit functions of names and of
    expressions with derivative kernels of every order, numeric and symbolic
    powers, sums and products."""
    if depth <= 0 or draw(st.integers(0, 4)) == 0:
        kind = draw(st.integers(0, 3))
        if kind == 0:
            return num(draw(st.one_of(
                st.integers(-20, 20),
                st.fractions(min_value=-5, max_value=5, max_denominator=7),
                st.floats(min_value=-1e300, max_value=1e300, allow_nan=False, width=64),
                st.sampled_from([1e-300, 2.5e-8, 1e22, 123456789.0, 0.1]))))
        return draw(st.sampled_from(NAMES))
    sub = _every_shape(depth - 1)
    op = draw(st.sampled_from(["add", "mul", "div", "pow", "sympow", "fn", "impl", "neg"]))
    if op == "add":
        return formac.core.canon.add_seq([draw(sub) for _ in range(draw(st.integers(2, 4)))])
    if op == "mul":
        return formac.core.canon.mul_seq([draw(sub) for _ in range(draw(st.integers(2, 3)))])
    if op == "div":
        return draw(sub) / draw(sub)
    if op == "pow":
        b = draw(sub)
        e = draw(st.sampled_from([2, 3, -1, -2, Fraction(1, 2), Fraction(-3, 2), 0.5]))
        if b.head == "NUM" and (b.args[0] <= 0 or type(e) is not int):
            b = sym("A")
        return power(b, num(e))
    if op == "sympow":
        return power(draw(st.sampled_from(NAMES)) + draw(sub), draw(st.sampled_from(NAMES)))
    if op == "fn":
        name = draw(st.sampled_from(sorted(KERNEL_FUNCTIONS)))
        return fn(name, *[draw(sub) for _ in range(KERNEL_FUNCTIONS[name].nargs)])
    if op == "impl":
        n = draw(st.integers(1, 3))
        plain = draw(st.booleans())
        pool = [x for x in NAMES if not x.args[1]] if plain else None
        args = (draw(st.lists(st.sampled_from(pool), min_size=n, max_size=n, unique=True))
                if plain else [draw(sub) for _ in range(n)])
        orders = tuple(draw(st.integers(0, 3)) for _ in range(n))
        base = draw(st.sampled_from([sym("Q"), sym("F"), sym("U", (3,)), sym("PHI")]))
        return impl(base, args, orders)
    return -draw(sub)


TERMS = st.one_of(ANY_TERM, _every_shape())
SETTINGS = settings(derandomize=True, deadline=None, max_examples=300, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.mark.slow
@SETTINGS
@given(TERMS)
def test_the_reader_reads_back_every_term(t):
    assert read(latex(t)) is t


@pytest.mark.slow
@SETTINGS
@given(TERMS, st.sampled_from([8, 30, 72]), st.sampled_from([None, "X(1,2)", "BETA"]))
def test_a_broken_display_reads_back(t, width, label):
    lhs = None if label is None else parse(label)
    text = block(lhs, t, width=width)
    check_structure(text, document=False)
    assert read_blocks(text) == [(lhs, t)]
    rows = BLOCK.fullmatch(text).group(1).split("\n")
    assert all(row.startswith(r"&\quad {}+ ") or row.startswith(r"&\quad {}- ")
               for row in rows[1:])
    # a long row is broken, a short one is not (the label is part of the first row)
    if len(rows) > 1:
        labelled = 0 if lhs is None else len(latex(lhs) + " &= ")
        assert labelled + len(latex(t)) > width


def test_breaks_fall_between_terms_inside_products_too():
    t = parse("MR*(B(1)+B(2)+B(3)+R(1)+R(2)+R(3))*(U(1)+U(2)+U(3))+A")
    text = block(parse("Y(2)"), t, width=20)
    rows = BLOCK.fullmatch(text).group(1).split("\n")
    assert rows[0] == r"Y_{2} &= A + \mathit{MR}\,(B_{1} + B_{2} \\"
    assert len(rows) > 3
    assert read_blocks(text) == [(parse("Y(2)"), t)]
    # never inside a fraction, a function or a power
    t = parse("SIN(A+B+C+D+E+F+G+H)+(A+B+C+D+E+F)**2+(A+B+C+D+E+F)/G")
    rows = BLOCK.fullmatch(block(None, t, width=10)).group(1).split("\n")
    assert [r.count("\\left(") - r.count("\\right)") for r in rows] == [0] * len(rows)
    assert not any("\\frac" in r and "}{" not in r for r in rows)


def test_an_atomized_name_prints_alone():
    assert block(parse("X(1)"), None) == "\\begin{align*}\nX_{1} &=\n\\end{align*}\n"


# -- structure --------------------------------------------------------------------------
def _balanced(text: str, where: str) -> None:
    depth = 0
    for m in re.finditer(r"\\[{}]|[{}]", text):
        if m.group() in ("\\{", "\\}"):
            continue
        depth += 1 if m.group() == "{" else -1
        assert depth >= 0, f"unbalanced '}}' in {where}"
    assert depth == 0, f"unbalanced '{{' in {where}"


def check_structure(text: str, document: bool = True) -> None:
    """What TeX needs of the text, checked without TeX."""
    _balanced(text, "the text")
    stack = []
    for m in re.finditer(r"\\(begin|end)\{([^}]*)\}", text):
        if m.group(1) == "begin":
            assert m.group(2) in ("document", "align*"), m.group(2)
            stack.append(m.group(2))
        else:
            assert stack and stack.pop() == m.group(2), f"\\end{{{m.group(2)}}} unmatched"
    assert not stack
    outside = BLOCK.sub("", text)
    assert "\\\\" not in outside and "&" not in outside.replace("\\&", "")
    for m in BLOCK.finditer(text):
        for row in m.group(1).split("\n"):
            body = row.removesuffix(" \\\\")
            _balanced(body, row)
            assert body.count("\\left") == body.count("\\right"), row
            assert body.count("&") == 1, row
    if document:
        assert text.startswith("% ")
        lines = text.splitlines()
        assert lines[1] == "\\documentclass{article}"
        assert "\\usepackage{amsmath}" in lines
        assert lines[-1] == "\\end{document}"


@pytest.fixture(scope="module")
def deck():
    return list(rotor_assignments())


def test_a_document_of_the_appendix_b_deck(deck):
    text = emit("latex", deck, name="APPENDIX_B")
    check_structure(text)
    assert "\\section*{APPENDIX\\_B}" in text
    got = read_blocks(text)
    assert [(str(label), value) for label, value in got] == [
        (lhs, value) for lhs, value in deck]
    assert text == document(deck, name="APPENDIX_B")  # the same through emit


def test_a_document_with_temporaries_reads_back_to_the_same_values(deck):
    text = document(deck, name="rotor", cse=True)
    check_structure(text)
    assert "\\mathrm{T1} &= " in text
    got = read_blocks(text)
    assert len(got) > len(deck)  # the temporaries come first
    # a value may be another variable already computed (X(3,1) = X(1,3)):
    # substitute what each one holds, in order
    values: dict = {}
    for label, value in got:
        if isinstance(label, str):
            continue  # a temporary: the reader substituted it already
        for name, known in values.items():
            value = formac.replace(value, name, known)
        values[label] = value
    # (a sum may be printed with its common factors taken out: the same
    # values, expanded)
    assert {str(k): formac.expand(v) for k, v in values.items()} == {
        k: formac.expand(v) for k, v in deck}
    assert "X_{3,1} &= X_{1,3}" in text


def test_interpreter_prints_appendix_a_in_latex():
    src = paper_file("appendix_a.formac").read_text()
    out = io.StringIO()
    it = Interpreter(printer="latex", out=out, width=60)
    it.run(parse_program(src, "appendix_a.formac"))
    it.close()
    text = out.getvalue()
    check_structure(text, document=False)
    assert "SKIP" not in text and "\n\n" not in text  # PUT SKIP leaves nothing
    got = read_blocks(text)
    assert [(str(label), value) for label, value in got] == [
        (label, value) for label, value in it.printed]
    assert len(got) == 63


def test_the_width_estimate_follows_the_printed_length():
    # rows of a broken display hold roughly ``width`` characters of formula
    t = formac.expand(parse("(B(1)+B(2)+B(3)+R(1)+R(2)+R(3)+CQ+SQ)**3"))
    for width in (30, 60, 120):
        rows = BLOCK.fullmatch(block(None, t, width=width)).group(1).split("\n")
        visible = [len(re.sub(r"\\[a-z]+|[{}_^&\\,]", "", r)) for r in rows[:-1]]
        assert max(visible) <= 1.6 * width and min(visible) >= 0.4 * width, (width, visible)


def test_split_rows_of_the_reader():
    # (a check of the test's own reader on a hand-made display)
    lhs, rhs = split_rows("X_{1} &= A \\\\\n&\\quad {}+ B")
    assert lhs == "X_{1}" and read(rhs) is parse("A+B")
    assert math.isfinite(read("1.5\\times 10^{-7}").args[0])
    assert set(GREEK) >= {"BETA", "RHO", "OMEGA"}

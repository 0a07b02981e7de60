"""Invalid scripts give one located message: tests/data/scripts/invalid/*.formac.

Each ``NAME.formac`` has a ``NAME.err`` with the exact expected line
``NAME.formac:LINE:COLUMN: message``; the positions were counted by hand
from the script text (see the comments in the scripts where they help).
"""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from formac.errors import FormacError, FormacSyntaxError, UnknownFunctionError
from formac.lang.interp import Interpreter
from formac.lang.parser import parse_program

DATA = Path(__file__).resolve().parents[1] / "data" / "scripts" / "invalid"
CASES = sorted(DATA.glob("*.formac"))

# the error kinds the language must report; each must have a script
REQUIRED = {
    "unknown_function", "unbalanced_open", "unbalanced_close", "subscript_not_integer",
    "subscript_out_of_range", "do_without_end", "freturn_outside", "division_by_zero",
    "replace_odd", "coeff_non_kernel", "unknown_function_suggestion", "end_without_semicolon",
    "error_in_procedure", "error_in_nested_procedure", "keyword_lower_case",
    # the model's checks at the end of the run
    "model_atom_not_declared", "model_entry_without_value", "model_lock_not_a_speed",
    "model_statement_misspelt",
}

# every statement of docs/language.md and docs/model.md, by its first word
STATEMENTS = (
    "LET", "DO", "END", "F_END", "F_FUNCTION", "F_RETURN", "PRINT_OUT", "PUNCH_F", "SAVE",
    "ATOMIZE", "PUT", "FORMAC_OPTIONS", "COORDINATE", "SPEED", "DYNAMICS", "DEFINE", "OUTPUT",
    "INTEGRAL", "PARAMETER", "INITIAL", "QUATERNION", "CONSERVED", "LOCK", "TIME", "APPLY",
)


def _run(path: Path) -> FormacError:
    src = path.read_text()
    with pytest.raises(FormacError) as info, Interpreter(out=io.StringIO()) as it:
        it.run(parse_program(src, path.name))
        it.finish()  # the end of the run, as the command line ends it: the model's checks
    return info.value


def test_every_required_error_kind_has_a_script():
    assert REQUIRED <= {p.stem for p in CASES}
    for p in CASES:
        assert p.with_suffix(".err").is_file(), p


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_error_message_and_position(path):
    err = _run(path)
    first, *calls = path.with_suffix(".err").read_text().splitlines()
    assert str(err) == first
    lines = path.read_text().split("\n")
    assert err.source == path.name
    assert 1 <= err.line <= len(lines)
    assert 1 <= err.column <= len(lines[err.line - 1]) + 1
    assert err.text == lines[err.line - 1]
    # the calls the error happened in, innermost first, each with its line
    assert [f"{s}:{line}:{col}: in the call of {name}"
            for s, line, col, _, name in err.calls] == calls
    for _, line, _, text, _ in err.calls:
        assert text == lines[line - 1]


def test_syntax_errors_are_found_without_running():
    # parse-only errors: no statement of the script runs
    for stem in ("unbalanced_open", "unbalanced_close", "do_without_end", "freturn_outside",
                 "unclosed_comment", "end_mismatch", "missing_operand"):
        path = DATA / f"{stem}.formac"
        with pytest.raises(FormacSyntaxError):
            parse_program(path.read_text(), path.name)


@pytest.mark.parametrize("word", STATEMENTS)
def test_a_statement_in_lower_case_is_told_its_upper_case_keyword(word):
    with pytest.raises(FormacSyntaxError) as info:
        parse_program(f"{word.lower()}(A);", "s.formac")
    assert str(info.value) == (f"s.formac:1:1: expected a statement (LET, DO, PRINT_OUT, ...), "
                               f"found '{word.lower()}'; did you mean {word}? (keywords are "
                               "upper case)")


def test_unknown_function_is_its_own_error_type():
    assert isinstance(_run(DATA / "unknown_function.formac"), UnknownFunctionError)


def test_statements_before_a_run_time_error_have_run():
    out = io.StringIO()
    it = Interpreter(printer="linear", out=out)
    with pytest.raises(FormacError) as info:
        it.run_text("LET(A = X + 1);\nPRINT_OUT(A);\nLET(B = 1/(A - A));\nPRINT_OUT(B);\n", "s")
    assert out.getvalue() == "A = 1+X\n"
    assert (info.value.line, info.value.column) == (3, 10)


def test_subscripted_name_with_bad_subscript_is_not_called_unknown_function():
    # B is not a LET target here, but K is a DO variable: the hint names the fix
    with pytest.raises(FormacError, match=r'subscript of B must be an integer, got K '
                                          r'\(a loop variable must be imported first: '
                                          r'LET\(K="K"\)\)'):
        Interpreter(out=io.StringIO()).run_text("DO K=1 TO 2; LET(A = B(K)); END;", "s")


def test_max_steps_stops_a_long_loop():
    with pytest.raises(FormacError, match=r"s:1:\d+: the script ran more than 100 steps"):
        Interpreter(out=io.StringIO(), max_steps=100).run_text(
            "DO J=1 TO 1000000; LET(A=1); END;", "s")


def test_procedure_recursion_is_bounded():
    src = ("F_FUNCTION(F); F: F_PROCEDURE(S); F_RETURN(F(S)); F_END F;\n"
           "LET(A = F(X));\n")
    with pytest.raises(FormacError, match=r"F_PROCEDURE calls nested more than 20 deep"):
        Interpreter(out=io.StringIO()).run_text(src, "s")


def test_deep_nesting_is_a_syntax_error_not_a_crash():
    src = "DO J=1 TO 1; " * 40 + "END; " * 40
    with pytest.raises(FormacSyntaxError, match="nested more than 32 deep"):
        parse_program(src, "s")

"""The code blocks of docs/model.md run as written.

A ``formac`` block whose first line is the comment ``/* NAME.formac ...`` is
saved as NAME.formac in a scratch folder: a script is run (it must run
without error), an effect file is parsed.  The ``python`` blocks then run in
order, in one namespace, in that folder (the derivation cache is there too).
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest

from formac.lang.interp import run_script
from formac.lang.parser import parse_effects

DOC = Path(__file__).resolve().parents[1] / "docs" / "model.md"
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```$", re.S | re.M)
NAME = re.compile(r"/\* (\w+\.formac)\b")


def blocks(kind: str) -> list[str]:
    return [text for k, text in BLOCK.findall(DOC.read_text()) if k == kind]


def test_the_doc_has_blocks_of_both_kinds():
    assert len(blocks("formac")) >= 3 and len(blocks("python")) >= 2
    assert {k for k, _ in BLOCK.findall(DOC.read_text())} <= {"formac", "python"}


def test_the_blocks_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("FORMAC_CACHE", str(tmp_path / "cache"))
    for text in blocks("formac"):
        name = NAME.match(text)
        assert name, f"a formac block must start with /* NAME.formac: {text[:40]!r}"
        (tmp_path / name.group(1)).write_text(text)
        if re.search(r"^\w+: EFFECT;", text, re.M):
            parse_effects(text, name.group(1))
        else:
            run_script(text, name.group(1), out=io.StringIO())
    namespace: dict = {}
    for text in blocks("python"):
        exec(compile(text, str(DOC), "exec"), namespace)


def test_the_effect_error_quoted_is_the_real_one():
    from formac import FormacError

    script, effect = blocks("formac")[:2]
    with pytest.raises(FormacError) as info:
        run_script(script.replace("APPLY(FORCES);", ""), "pendulum.formac",
                   out=io.StringIO(), effects=[("damper.formac", effect)])
    message = "damper.formac:2:1: effect damper.formac: the script has no APPLY(FORCES)"
    assert str(info.value) == message
    assert f"`{message}`" in " ".join(DOC.read_text().split())

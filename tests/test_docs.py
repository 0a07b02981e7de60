"""Every code block of the documentation runs and prints what it shows.

The pages are every ``.md`` file of the repository (README.md, docs/*.md,
examples/README.md, ...).  A fenced block
is one of (docs/README.md tells writers the same):

* ``python``: a doctest session when it has ``>>>`` lines (compared as
  doctest does, with ``...`` matching anything), else a script whose
  printed output must be the ``output`` block after it, if there is one.
  The python blocks of a page share one namespace.
* ``formac``: a script, saved as ``example.formac`` (as ``NAME.formac`` when
  its first line is the comment ``/* NAME.formac ... */``) and run as
  ``formac run FILE OPTIONS``, OPTIONS being the rest of the fence line
  (```` ```formac --print linear ````).  What it prints (stdout, then
  stderr) must be the ``output`` block after it; without one it must run
  without error.  A block that starts ``NAME: EFFECT;`` is an effect file
  (docs/model.md): saved under its name, it must read as one, and later
  blocks give it to their runs.
* ``sh``: commands, one a line (``#`` comments, ``&&`` chains, ``NAME=VALUE``
  words before a command for its environment): ``formac``, ``python``,
  ``cat`` and ``mkdir -p``.  What they print (each command's stdout, then its
  stderr) must be the ``output`` block after it; without one each must
  succeed.  Three commands are never run, by rule: ``python -m pip
  install`` (the tests run where everything is installed), ``python -m
  pytest`` (the suite cannot run itself) and ``python -m rotor_example
  accuracy`` without ``--quick`` (it runs for minutes).  The files the
  README's commands write are in ``out/`` (ignored by git), so that they
  leave nothing in the checkout.
* ``output``: the expected output of the block before it.
* a block on the line after ``<!-- not run: REASON -->`` is not run;
* a ``formac`` block on the line after ``<!-- part of PATH -->`` is a piece
  of the repository's file PATH: it is not run alone, but the pieces of a
  page, put together in order, must be the whole file, which must run.

Each page runs in its own scratch folder that links to the repository's
files (relative paths work as in a checkout, and what the blocks write stays
in the scratch folder); the derivation cache (``FORMAC_CACHE``) is in there
too, for the commands and for the python blocks.

Tables of error examples (rows ```| `SCRIPT` | `example.formac:L:C: message` |```)
are checked too: each script, run as ``example.formac``, must report that
message on the first line of its error output.
"""

from __future__ import annotations

import contextlib
import doctest
import io
import itertools
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from formac.cli import main
from formac.lang.lexer import tokenize
from formac.lang.parser import parse_effects

REPO = Path(__file__).resolve().parents[1]
# folders of what a build, a run or mutation testing (mutants/) leaves behind, which
# hold no pages
NOT_PAGES = {"build", "dist", "__pycache__", "mutants"}


def _is_page(path: Path) -> bool:
    folders = path.relative_to(REPO).parts[:-1]
    return not any(f.startswith(".") or f in NOT_PAGES or f.endswith(".egg-info")
                   for f in folders)


PAGES = sorted(p for p in REPO.rglob("*.md") if _is_page(p))
LANGUAGES = {"python", "formac", "sh", "output"}

# commands never run, by rule (docs/README.md lists them for writers)
NOT_RUN_COMMANDS = {
    ("python", "-m", "pip", "install"): "the tests run where everything is installed",
    ("python", "-m", "pytest"): "the test suite cannot run itself",
    ("python", "-m", "rotor_example", "accuracy"): "it runs for minutes",
}

# commands of the README known to fail, with why: each must still fail, and
# must still be in a page (remove the entry when the command is mended)
KNOWN_BROKEN: dict[str, str] = {}

# pages linked to that other work provides: each must not exist yet
# (remove the entry when it does)
PENDING_PAGES: dict[str, str] = {}

ASSIGNMENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=")
NOT_RUN = re.compile(r"^<!-- not run: (?P<reason>\S.*?) -->$")
PART_OF = re.compile(r"^<!-- part of (?P<path>\S+) -->$")
FENCE = re.compile(r"^```(?P<info>.*)$")
ERROR_ROW = re.compile(r"^\| `(?P<script>[^`]+)` \| `(?P<message>example\.formac:[^`]+)` \|")
LINK = re.compile(r"\[[^\]]*\]\((?P<target>[^)\s]+)\)")
NAMED = re.compile(r"^/\* (?P<name>\w+\.formac)\b")


@dataclass
class Block:
    page: Path
    line: int  # of the opening fence, 1-based
    lang: str
    options: list[str]
    text: str
    not_run: str | None = None
    part_of: str | None = None
    output: Block | None = field(default=None, repr=False)

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(REPO)}:{self.line}"


def blocks_of(page: Path) -> list[Block]:
    """The fenced blocks of a page, each runnable one with its output block."""
    lines = page.read_text().splitlines()
    out: list[Block] = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        info = m["info"].split()
        assert info, f"{page.relative_to(REPO)}:{i + 1}: a code block without a language"
        j = i + 1
        while j < len(lines) and lines[j] != "```":
            j += 1
        assert j < len(lines), f"{page.relative_to(REPO)}:{i + 1}: an unclosed code block"
        prev = lines[i - 1] if i else ""
        reason = NOT_RUN.match(prev)
        part = PART_OF.match(prev)
        block = Block(page, i + 1, info[0], info[1:], "".join(x + "\n" for x in lines[i + 1:j]),
                      reason["reason"] if reason else None, part["path"] if part else None)
        if block.lang == "output":
            assert out and out[-1].lang != "output" and out[-1].output is None, \
                f"{block.where}: an output block must follow the block it belongs to"
            out[-1].output = block
        out.append(block)
        i = j + 1
    return out


class Scratch:
    """A folder that links to the repository's files, where a page's blocks run."""

    def __init__(self, root: Path) -> None:
        self.root = root
        for entry in REPO.iterdir():
            if not entry.name.startswith("."):
                (root / entry.name).symlink_to(entry)
        self.settings = {"FORMAC_CACHE": str(root / ".cache"), "MPLBACKEND": "Agg"}
        self.env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep +
                    os.environ.get("PYTHONPATH", ""), **self.settings}
        self.namespace: dict = {"__name__": "__doc__"}

    @contextlib.contextmanager
    def inside(self):
        """In the folder, with its settings in the environment (what runs in
        this process must not write to the user's cache)."""
        cwd = os.getcwd()
        saved = {k: os.environ.get(k) for k in self.settings}
        os.chdir(self.root)
        os.environ.update(self.settings)
        try:
            yield
        finally:
            os.chdir(cwd)
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


def _capture(fn) -> tuple[object, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        result = fn()
    return result, out.getvalue(), err.getvalue()


def is_effect_file(text: str) -> bool:
    """True if ``text`` starts as an effect file does, ``NAME: EFFECT;``."""
    ts = tokenize(text)
    return len(ts) > 3 and ts[0].kind == "NAME" and \
        [(t.kind, t.text) for t in ts[1:3]] == [("OP", ":"), ("NAME", "EFFECT")]


def run_formac(block: Block, scratch: Scratch) -> tuple[int, str]:
    """Save the block and run it with ``formac run`` (an effect file is only
    read); the exit status and what it printed."""
    named = NAMED.match(block.text)
    name = named["name"] if named else "example.formac"
    (scratch.root / name).write_text(block.text)
    if is_effect_file(block.text):
        assert named and not block.options, \
            f"{block.where}: an effect file needs a name, /* NAME.formac */, and no options"
        parse_effects(block.text, name)
        return 0, ""
    with scratch.inside():
        status, out, err = _capture(lambda: main(["run", name, *block.options]))
    assert (status != 0) == bool(err), f"{block.where}: status {status} with stderr {err!r}"
    return status, out + err


def _not_run_rule(argv: list[str]) -> str | None:
    if argv[:4] == ["python", "-m", "rotor_example", "accuracy"] and "--quick" in argv:
        return None  # seconds, not minutes
    for prefix, reason in NOT_RUN_COMMANDS.items():
        if tuple(argv[: len(prefix)]) == prefix:
            return reason
    return None


def run_sh(block: Block, scratch: Scratch) -> tuple[list[int], str]:
    statuses, printed = [], []
    for line in block.text.splitlines():
        words = shlex.split(line, comments=True)
        if not words:
            continue
        command = " ".join(words)
        parts: list[list[str]] = [[]]
        for w in words:
            if w == "&&":
                parts.append([])
            else:
                parts[-1].append(w)
        for argv in parts:
            assigned = {}  # NAME=VALUE words before the command: its environment
            while argv and ASSIGNMENT.match(argv[0]):
                name, _, value = argv.pop(0).partition("=")
                assigned[name] = value
            if _not_run_rule(argv):
                continue
            if argv[0] == "formac":
                argv = [sys.executable, "-m", "formac", *argv[1:]]
            elif argv[0] == "python":
                argv = [sys.executable, *argv[1:]]
            elif argv[:2] == ["mkdir", "-p"]:
                for folder in argv[2:]:
                    (scratch.root / folder).mkdir(parents=True, exist_ok=True)
                continue
            else:
                assert argv[0] == "cat", f"{block.where}: {argv[0]!r} is not a command the " \
                    "documentation tests run (mark the block <!-- not run: REASON -->)"
            proc = subprocess.run(argv, cwd=scratch.root, env={**scratch.env, **assigned},
                                  capture_output=True,
                                  text=True, stdin=subprocess.DEVNULL, timeout=600)
            printed.append(proc.stdout + proc.stderr)
            if command in KNOWN_BROKEN:
                assert proc.returncode != 0, f"{block.where}: {command!r} works now: remove " \
                    "it from KNOWN_BROKEN"
                break
            statuses.append(proc.returncode)
            if proc.returncode != 0:
                break
    return statuses, "".join(printed)


def run_python(block: Block, scratch: Scratch) -> str:
    if any(line.lstrip().startswith(">>> ") for line in block.text.splitlines()):
        test = doctest.DocTestParser().get_doctest(block.text, scratch.namespace, block.where,
                                                   str(block.page), block.line)
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
        report = io.StringIO()
        with scratch.inside():
            runner.run(test, out=report.write, clear_globs=False)
        scratch.namespace.update(test.globs)  # (a DocTest works on a copy of its globals)
        assert runner.failures == 0, f"{block.where}: a doctest failed\n{report.getvalue()}"
        return ""
    code = compile(block.text, block.where, "exec")
    with scratch.inside():
        _, out, err = _capture(lambda: exec(code, scratch.namespace))
    return out + err


def run_page(page: Path, tmp_path: Path) -> int:
    """Run every block of ``page``; return how many ran."""
    scratch = Scratch(tmp_path)
    ran = 0
    parts: dict[str, list[str]] = {}
    for block in blocks_of(page):
        assert block.lang in LANGUAGES, f"{block.where}: unknown code block language " \
            f"{block.lang!r} (one of {sorted(LANGUAGES)})"
        if block.part_of:
            assert block.lang == "formac" and block.output is None, block.where
            parts.setdefault(block.part_of, []).append(block.text)
            continue
        if block.lang == "output" or block.not_run:
            continue
        if block.lang == "formac":
            status, printed = run_formac(block, scratch)
            if block.output is None:
                assert status == 0, f"{block.where}: the script failed:\n{printed}"
        elif block.lang == "sh":
            statuses, printed = run_sh(block, scratch)
            if block.output is None:
                assert not any(statuses), f"{block.where}: a command failed:\n{printed}"
        else:
            printed = run_python(block, scratch)
        if block.output is not None:
            assert printed == block.output.text, (
                f"{block.where}: the output differs from the block at "
                f"{block.output.where}\n--- shown\n{block.output.text}--- printed\n{printed}")
        ran += 1
    for path, texts in parts.items():
        assert "".join(texts) == (REPO / path).read_text(), \
            f"{page.relative_to(REPO)}: its pieces of {path} are not the whole file"
        with scratch.inside():
            status, _, err = _capture(lambda p=path: main(["run", p, "--print", "linear"]))
        assert (status, err) == (0, ""), f"{path}: {err}"
        ran += 1
    return ran


#: The pages whose blocks run for seconds (simulations, derivations of model
#: folders): left out of the fast selection, run by --all and CI.
SLOW_PAGES = {"README.md", "docs/model.md", "docs/tutorial.md", "examples/README.md"}


@pytest.mark.parametrize("page", [
    pytest.param(p, id=str(p.relative_to(REPO)),
                 marks=[pytest.mark.slow] if str(p.relative_to(REPO)) in SLOW_PAGES else [])
    for p in PAGES])
def test_the_code_blocks_of_a_page_run_and_print_what_it_shows(page, tmp_path):
    assert run_page(page, tmp_path) > 0


def _error_rows(page: Path):
    for n, line in enumerate(page.read_text().splitlines(), 1):
        m = ERROR_ROW.match(line)
        if m:
            yield n, m["script"], m["message"]


ERROR_PAGES = [p for p in PAGES if any(True for _ in _error_rows(p))]


@pytest.mark.parametrize("page", ERROR_PAGES, ids=lambda p: str(p.relative_to(REPO)))
def test_the_error_tables_show_the_real_messages(page, tmp_path):
    scratch = Scratch(tmp_path)
    wrong = []
    for n, script, message in _error_rows(page):
        (tmp_path / "example.formac").write_text(script + "\n")
        with scratch.inside():
            status, _, err = _capture(lambda: main(["run", "example.formac"]))
        first = err.splitlines()[0] if err else ""
        if status != 2 or first != message:
            wrong.append(f"line {n}: {script}\n  shown:   {message}\n  printed: {first}")
    assert not wrong, "\n".join(wrong)


def test_every_page_is_in_the_index_and_every_link_resolves():
    index = (REPO / "docs" / "README.md").read_text()
    readme = (REPO / "README.md").read_text()
    for page in (REPO / "docs").glob("*.md"):
        if page.name != "README.md":
            assert f"]({page.name})" in index, f"docs/README.md does not link {page.name}"
            assert f"`{page.name}`" in readme, f"README.md's layout does not list {page.name}"
    assert "](docs/README.md)" in readme
    pending_seen = set()
    for page in PAGES:
        for m in LINK.finditer(page.read_text()):
            target = m["target"].split("#")[0]
            if not target or re.match(r"^[a-z]+:", target):
                continue
            path = (page.parent / target).resolve()
            rel = path.relative_to(REPO).as_posix() if path.is_relative_to(REPO) else None
            if rel in PENDING_PAGES:
                pending_seen.add(rel)
                assert not path.exists(), f"{rel} exists now: remove it from PENDING_PAGES"
                continue
            assert path.exists(), f"{page.relative_to(REPO)}: the link {m['target']} is broken"
    assert pending_seen == set(PENDING_PAGES)


def test_the_rules_refer_to_the_pages():
    text = "".join(p.read_text() for p in PAGES)
    for command in KNOWN_BROKEN:
        assert command in text, f"{command!r} is in no page now: remove it from KNOWN_BROKEN"
    rules = (REPO / "docs" / "README.md").read_text()
    for prefix in NOT_RUN_COMMANDS:
        assert f"`{' '.join(prefix)}`" in rules, f"docs/README.md does not list {prefix}"


# the options of the commands that name a file or folder they write
WRITES = {"-o", "--output", "--json", "--csv", "--plot", "--punch", "--npz"}


def test_the_readme_commands_write_into_the_ignored_out_folder():
    """Every file a README command writes is under ``out/``, which .gitignore
    ignores: following the README leaves nothing in the checkout."""
    assert "/out/" in (REPO / ".gitignore").read_text().splitlines()
    written = []
    for block in blocks_of(REPO / "README.md"):
        if block.lang != "sh":
            continue
        for line in block.text.splitlines():
            words = shlex.split(line, comments=True)
            written += [(line, b) for a, b in itertools.pairwise(words) if a in WRITES]
    assert len(written) >= 10  # (the README's ten commands that write files)
    assert [(line, path) for line, path in written if not path.startswith("out/")] == []

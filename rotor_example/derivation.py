"""Running a rotor program through formac, and the products it writes.

:func:`derive` runs a ``.formac`` program (the paper's ``rotor.formac`` or a
scene's program from :func:`rotor_example.effects.program`) with formac's
interpreter and collects its PRINT_OUT/PUNCH_F values.  :func:`write_products`
writes, to a folder:

* ``rotor.f``: the PUNCH_F deck of ``X``, ``Y``, ``KE``, ``H`` (and the effects'
  powers) as a compilable FORTRAN SUBROUTINE;
* ``rotor_xy.py``, ``rotor_invariants.py`` and, when the program derives
  effect powers, ``rotor_power.py``: numpy source with shared subexpressions;
* ``outputs.txt``: every derived value in the one-line form (formac.parse
  reads it back: this is how a cached model gets its terms without deriving);
* ``program.formac``: the program that was run;
* ``summary.json``: the effect set, the generalized speeds, entries, terms,
  operation counts, the generated functions' inputs, derivation time.

The derivation cache (:func:`cache_dir`) keeps one such folder per program:
its key hashes the program text, the effect set, the formac version and the
code-generation version, so a scene with other effects, an edited script or
a new formac derives again.
"""

from __future__ import annotations

import hashlib
import inspect
import io
import json
import os
import time
from dataclasses import dataclass
from importlib import util as importlib_util
from pathlib import Path

import formac
from formac.cli import write_atomically

__all__ = ["CODEGEN_VERSION", "SCRIPT", "Derivation", "cache_dir", "derive", "key",
           "write_products"]

SCRIPT = Path(__file__).with_name("rotor.formac")
CODEGEN_VERSION = "2"
GROUPS = {"xy": ("X", "Y"), "invariants": ("KE", "H"), "power": ("POW",)}


def cache_dir() -> Path:
    """Where derivations are cached: ``$FORMAC_CACHE``, else
    ``$XDG_CACHE_HOME/formac``, else ``~/.cache/formac``."""
    if os.environ.get("FORMAC_CACHE"):
        return Path(os.environ["FORMAC_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "formac"


def key(script: str, effects: tuple) -> str:
    """The cache key of a program and its effect set."""
    h = hashlib.sha256()
    for part in (script, "|".join(effects), formac.__version__, CODEGEN_VERSION):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


def write_atomic(path: Path, data: str | bytes, mode: int | None = None) -> None:
    """Write atomically (:func:`formac.cli.write_atomically`), making the
    folder first.  ``mode``: the file's permissions (else the umask's)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(path, data, mode)


@dataclass
class Derivation:
    """What a run of the program produced."""

    outputs: dict  # lhs text -> Term, in the order the program produced them
    seconds: float
    printed: str = ""
    script: str = ""

    def group(self, prefix: str) -> list:
        """The outputs whose name (before any subscript) is ``prefix``, or, for
        ``"POW"``, starts with it."""
        if prefix == "POW":
            return [(k, v) for k, v in self.outputs.items() if k.startswith("POW")]
        return [(k, v) for k, v in self.outputs.items() if k.split("(")[0] == prefix]


def derive(script: str | None = None, source: str = "rotor.formac") -> Derivation:
    """Run the program through formac; its PRINT_OUT text goes to ``printed``."""
    from formac.lang.interp import run_script

    text = SCRIPT.read_text() if script is None else script
    out = io.StringIO()
    t0 = time.perf_counter()
    interp = run_script(text, source, out=out, printer="linear")
    seconds = time.perf_counter() - t0
    outputs: dict = {}
    for lhs, value in interp.outputs:
        outputs[lhs] = value
    return Derivation(outputs, seconds, out.getvalue(), text)


def import_source(path: Path, name: str):
    """The function ``name`` of a generated module."""
    spec = importlib_util.spec_from_file_location(f"_formac_generated_{name}", path)
    mod = importlib_util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return getattr(mod, name)


def _terms(d: Derivation) -> dict:
    return {k: (len(v.args[1]) if v.head == "ADD" else 1) for k, v in d.outputs.items()}


def write_products(d: Derivation, folder: Path, effects=None, speeds=None) -> dict:
    """Write the deck, the numpy modules, the outputs, the program and the summary.

    Parameters
    ----------
    d : Derivation
    folder : path
    effects : iterable of str, optional
        The program's effect set (default: the paper's, F and T).
    speeds : sequence of int, optional
        Its generalized speeds, paper numbering (default 1..7).

    Returns
    -------
    dict
        The summary (also written as ``summary.json``).
    """
    from formac.printing import fortran, numpy_code
    from rotor_example.effects import PAPER_EFFECTS, SPEEDS

    effects = tuple(sorted(PAPER_EFFECTS if effects is None else effects))
    speeds = tuple(SPEEDS if speeds is None else speeds)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    groups = {name: [kv for p in prefixes for kv in d.group(p)]
              for name, prefixes in GROUPS.items()}
    deck = fortran.subroutine(groups["xy"] + groups["invariants"] + groups["power"],
                              name="ROTOR", double=True, cse=False)
    write_atomic(folder / "rotor.f", deck)
    ops, inputs = {}, {}
    for fname, assignments in groups.items():
        path = folder / f"rotor_{fname}.py"
        if not assignments:
            if path.exists():
                path.unlink()
            continue
        src, _, count = numpy_code._generate(assignments, fname, True, None)
        write_atomic(path, src)
        ops[fname] = count.as_dict()
        inputs[fname] = list(inspect.signature(_function_of(src, fname)).parameters)
    write_atomic(folder / "outputs.txt",
                 "".join(f"{k} = {formac.linear(v)}\n" for k, v in d.outputs.items()))
    if d.script:
        write_atomic(folder / "program.formac", d.script)
    summary = {
        "effects": list(effects),
        "speeds": list(speeds),
        "entries": {"X": len(d.group("X")), "Y": len(d.group("Y")), "KE": len(d.group("KE")),
                    "H": len(d.group("H")), "POW": len(d.group("POW"))},
        "powers": [k for k, _ in groups["power"]],
        "inputs": inputs,
        "terms": _terms(d),
        "operations": ops,
        "derive_seconds": d.seconds,
        "formac_version": formac.__version__,
    }
    write_atomic(folder / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return summary


def _function_of(src: str, name: str):
    namespace: dict = {}
    exec(compile(src, f"<generated {name}>", "exec"), namespace)
    return namespace[name]

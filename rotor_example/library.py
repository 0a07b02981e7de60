"""The library of decks: for each configuration of :data:`rotor_example.kane.LIBRARY`,
its ``.formac`` program and the code formac derives from it.

:func:`write_library` writes into a folder, for a configuration ``NAME``:

* ``NAME.formac``: the program (:func:`rotor_example.kane.program`, the
  abbreviated form), which runs with ``formac run`` and ``formac simulate``;
* ``NAME.f``: the FORTRAN deck of the model, a double precision SUBROUTINE
  (:func:`formac.derivation.deck`);
* ``NAME.c``: a C function of the same quantities (:func:`formac.derivation.c_code`);
* ``NAME.py``: the numpy model code, ``rhs`` and ``outputs``
  (:func:`formac.derivation.model_code`, the ``model.py`` of a model folder);

and for the whole library ``index.json`` (per configuration: name,
description, degrees of freedom, files, and the operation counts with and
without CSE of the FORTRAN deck, the C function and each function of the
numpy code) and ``index.md``, the same as tables.  These files are the same
bytes at every run.  The derivation times, which are not, are in
``timings.json`` alone.  Every file is written atomically.
"""

from __future__ import annotations

import io
import json
import time
from dataclasses import dataclass
from pathlib import Path

from formac import derivation
from formac.lang.interp import run_script
from formac.numeric.files import write_atomic
from rotor_example import kane

__all__ = ["DESCRIPTIONS", "FORM", "Deck", "LibraryError", "build", "write_library"]

#: The form of every program of the library.
FORM = "abbreviated"

#: What each configuration of :data:`rotor_example.kane.LIBRARY` is.
DESCRIPTIONS = {
    "paper_rotor": "the rotor spacecraft of Levinson (1977): a main body B and one "
                   "unbalanced rotor on the axis b1",
    "dual_spin": "a dual-spin spacecraft: a slowly turning platform and a large balanced "
                 "rotor spinning fast about b3",
    "reaction_wheels": "three orthogonal reaction wheels, along b1, b2 and b3, each at its "
                       "own point of B",
    "boom2": "a spacecraft with a 2-link folding boom on revolute joints",
    "boom5": "a spacecraft with a 5-link folding boom on revolute joints",
}

#: What the files of a configuration hold, by suffix.
KINDS = {".formac": "program", ".f": "fortran", ".c": "c", ".py": "numpy"}


class LibraryError(ValueError):
    """A library that cannot be written: an unknown name, a folder that is not
    writable."""


@dataclass
class Deck:
    """One configuration of the library: its files (name -> text), its degrees
    of freedom, its operation counts and how long it took."""

    name: str
    description: str
    dof: int
    files: dict
    operations: dict
    derive_seconds: float
    codegen_seconds: float

    def entry(self) -> dict:
        """The configuration's entry in ``index.json``."""
        return {"name": self.name, "description": self.description, "dof": self.dof,
                "form": FORM, "files": {KINDS[Path(f).suffix]: f for f in self.files},
                "operations": self.operations}


def _counts(pair) -> dict:
    cse, plain = pair
    return {"cse": cse.as_dict(), "plain": plain.as_dict()}


def build(name: str) -> Deck:
    """The program of the configuration ``name`` and the code derived from it."""
    if name not in kane.LIBRARY:
        raise LibraryError(f"no configuration {name!r} in the library (known: "
                           f"{', '.join(kane.LIBRARY)})")
    system = kane.LIBRARY[name]
    text = kane.program(system, form=FORM)
    t0 = time.perf_counter()
    spec = run_script(text, f"{name}.formac", out=io.StringIO(), printer="linear",
                      keep_outputs=False).model_spec()
    t1 = time.perf_counter()
    fortran, fortran_ops = derivation.deck_code(spec)
    c, c_ops = derivation.c_code(spec)
    numpy = derivation.model_code(spec)
    ops = {"fortran": _counts(fortran_ops), "c": _counts(c_ops)}
    ops |= {f"numpy {f}": _counts(pair) for f, pair in numpy.ops.items()}
    files = {f"{name}.formac": text, f"{name}.f": fortran, f"{name}.c": c,
             f"{name}.py": numpy.source}
    return Deck(name, DESCRIPTIONS[name], system.speeds, files, ops, t1 - t0,
                time.perf_counter() - t1)


def index_md(decks) -> str:
    """The readable index: one table of the configurations, one of their
    operation counts."""
    lines = ["# The library of decks", "",
             "Kane's-method programs written by `rotor_example.kane` (the "
             f"{FORM} form) and the code formac derives from them.  Operations are "
             "adds, multiplies, divides and calls, with CSE (and without).  The "
             "derivation times are in `timings.json`.", "",
             "| configuration | dof | description | files |", "|---|---|---|---|"]
    for d in decks:
        lines.append(f"| {d.name} | {d.dof} | {d.description} | "
                     + ", ".join(f"`{f}`" for f in d.files) + " |")
    kinds = list(decks[0].operations) if decks else []
    lines += ["", "| configuration | " + " | ".join(kinds) + " |",
              "|---|" + "---|" * len(kinds)]
    for d in decks:
        cells = [f"{o['cse']['operations']} ({o['plain']['operations']})"
                 for o in d.operations.values()]
        lines.append(f"| {d.name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_library(folder, only=None, log=None) -> list[Deck]:
    """Write the library (every configuration, or those named in ``only``)
    into ``folder``; return the decks.  ``log`` is called with a line per
    configuration written."""
    names = list(only) if only else list(kane.LIBRARY)
    for name in names:
        if name not in kane.LIBRARY:
            raise LibraryError(f"no configuration {name!r} in the library (known: "
                               f"{', '.join(kane.LIBRARY)})")
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise LibraryError(f"cannot create the folder {folder}: {e.strerror}") from None
    decks = []
    for name in dict.fromkeys(names):
        deck = build(name)
        for file, text in deck.files.items():
            _write(folder / file, text)
        decks.append(deck)
        if log is not None:
            log(f"{name}: {deck.dof} dof, derived in {deck.derive_seconds:.2f} s, "
                f"FORTRAN {deck.operations['fortran']['cse']['operations']} operations "
                f"with CSE ({deck.operations['fortran']['plain']['operations']} without)")
    index = {"form": FORM, "configurations": [d.entry() for d in decks]}
    _write(folder / "index.json", json.dumps(index, indent=2) + "\n")
    _write(folder / "index.md", index_md(decks))
    timings = {d.name: {"derive_seconds": d.derive_seconds,
                        "codegen_seconds": d.codegen_seconds} for d in decks}
    _write(folder / "timings.json", json.dumps(timings, indent=2) + "\n")
    return decks


def _write(path: Path, text: str) -> None:
    try:
        write_atomic(path, text)
    except OSError as e:
        raise LibraryError(f"cannot write {path}: {e.strerror or e}") from None

"""The C backend: a model's whole right-hand side compiled by gcc and called
through ctypes.

A model folder derived for the C backend holds ``model.c``
(:func:`formac.derivation.rhs_c`): one function ``formac_rhs`` that computes
the definitions and intermediates, X, Y and the rates (into a workspace), solves
``X*UDOT = Y`` (Cholesky of -X where the model declares it symmetric positive
definite, else LU with partial pivoting) and writes the value of the
first-order system.  :func:`library` compiles it once into the folder
(``model-KEY.so``, KEY a hash of the source and the compiler's flags,
written by :func:`formac.numeric.files.write_atomic`), and
:class:`CompiledRhs` calls it on preallocated arrays: per call it copies the
state in, makes one ctypes call and copies the value out.

The flags keep IEEE arithmetic as written: ``-O2 -std=c99
-ffp-contract=off`` (no fused multiply-adds, no ``-ffast-math``, no
``-march``), so the same source gives the same numbers on every x86-64 or
aarch64 machine with the same C library.  Only the right-hand side is
compiled: the outputs, the conditions and the first solve of every segment
are the numpy code's (:mod:`formac.numeric.evaluator`).
"""

from __future__ import annotations

import ctypes
import hashlib
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from formac.numeric.files import write_atomic
from formac.numeric.solve import singular_message
from formac.numeric.status import NonFinite, Singular

__all__ = ["BACKENDS", "FLAGS", "BackendError", "CompiledRhs", "library"]

#: The backends of a model's right-hand side.
BACKENDS = ("numpy", "c")
#: gcc's flags: optimised, and IEEE arithmetic exactly as the source writes it.
FLAGS = ("-O2", "-fno-tree-slp-vectorize", "-std=c99", "-ffp-contract=off", "-fno-fast-math",
         "-fPIC", "-shared")


class BackendError(ValueError):
    """The C backend cannot run: no gcc, or gcc failed (one line)."""


def library(source_path: Path) -> Path:
    """The shared library of ``model.c`` at ``source_path``, compiled into its
    folder unless a library of the same source and flags is there."""
    source = source_path.read_bytes()
    key = hashlib.sha256(source + "\0".join(FLAGS).encode()).hexdigest()[:16]
    target = source_path.with_name(f"model-{key}.so")
    if target.is_file():
        return target
    gcc = shutil.which("gcc")
    if gcc is None:
        raise BackendError("the C backend needs gcc, which is not on PATH (install gcc, or "
                           "use the numpy backend)")
    with tempfile.TemporaryDirectory(prefix="formac-cc-") as tmp:
        out = Path(tmp) / "model.so"
        try:
            done = subprocess.run([gcc, *FLAGS, "-o", str(out), str(source_path), "-lm"],
                                  capture_output=True, text=True)
        except OSError as e:
            raise BackendError(f"the C backend: gcc could not run: {e.strerror or e}") from None
        if done.returncode != 0:
            lines = done.stderr.strip().splitlines() or ["no message"]
            first = next((x for x in lines if "error" in x), lines[-1])
            raise BackendError(f"the C backend: gcc failed on {source_path}: {first}")
        write_atomic(target, out.read_bytes(), 0o755)
    return target


class CompiledRhs:
    """``formac_rhs`` of a compiled ``model.c``, checked against the model's
    numbers of speeds, coordinates and integrals."""

    def __init__(self, source_path: Path, speeds: int, coordinates: int, integrals: int,
                 spd: bool) -> None:
        path = library(source_path)
        try:
            lib = ctypes.CDLL(str(path))
            dims = tuple((ctypes.c_int * 4).in_dll(lib, "formac_dims"))
            fn = lib.formac_rhs
        except (OSError, AttributeError, ValueError) as e:
            raise BackendError(f"the C backend: {path} is no model library: {e}") from None
        if dims[:3] != (speeds, coordinates, integrals):
            raise BackendError(f"the C backend: {source_path} has {dims[0]} speeds, {dims[1]} "
                               f"coordinates and {dims[2]} integrals; the model has {speeds}, "
                               f"{coordinates} and {integrals}")
        fn.restype = ctypes.c_int  # (no argtypes: the arguments are ctypes objects, made once)
        self.fn, self.path, self.spd, self.words = fn, path, spd, dims[3]
        self.speeds, self.coordinates, self.integrals = speeds, coordinates, integrals

    def function(self, p, free=None, integrals=(), dynamic=()):
        """``f(t, y)`` of the first-order system, as
        :meth:`formac.numeric.evaluator.ModelCode.function` with the solve of
        :func:`formac.numeric.solve.fast_solver` (``free``: the speeds that are
        not locked, default all): it raises NonFinite and Singular as they do."""
        ns, nq = self.speeds, self.coordinates
        rows = np.array([int(i) for i in integrals], dtype=np.intc)
        free_ = np.arange(ns, dtype=np.intc) if free is None else np.array(free, dtype=np.intc)
        params = np.array([float(v) for v in p], dtype=float)
        y_in = np.zeros(nq + ns + max(self.integrals, rows.size))
        head = y_in[:nq + ns + rows.size]  # (the state f is given: the integrals are not read)
        out = np.zeros(nq + ns + rows.size)
        shape = head.shape
        sign = ctypes.c_int(0)
        work = np.zeros(self.words)  # what the right-hand side computes on the way
        fn, spd, copy, copyto, double = self.fn, self.spd, out.copy, np.copyto, ctypes.c_double
        ptr, num = ctypes.c_void_p, ctypes.c_int
        args = (ptr(y_in.ctypes.data), ptr(params.ctypes.data), ptr(free_.ctypes.data),
                num(free_.size), ptr(rows.ctypes.data if rows.size else None), num(rows.size),
                ptr(out.ctypes.data), ctypes.byref(sign), ptr(work.ctypes.data))
        keep = (y_in, params, free_, rows, out, sign, work)  # (what the pointers point into)
        dynamic = tuple((tuple(pos), g) for pos, g in dynamic)
        first = [0]  # the sign of det X at the first call (LU)

        def f(t, y):
            if y.shape != shape:
                raise ValueError(f"the state has {np.size(y)} numbers, the right-hand side "
                                 f"reads {head.size}")
            copyto(head, y)
            for pos, g in dynamic:
                params[list(pos)] = g(t)
            status = fn(double(t), *args)
            if status:
                if status > 0:
                    raise Singular(singular_message(spd, t, status), t)
                raise NonFinite(t, "X or Y") if status == -1 else NonFinite(t)
            if not spd:
                if first[0] == 0:
                    first[0] = sign.value
                elif sign.value != first[0]:
                    raise Singular(singular_message(False, t, 0), t)
            return copy()

        f.finite_checked = True
        f.keep = keep
        return f

"""Deriving a model: a ``.formac`` script (with its effect files and outside
constants) run to a *model folder*, the files the numeric layer reads.

:func:`derive_model` runs the script, resolves its
:class:`~formac.lang.model.ModelSpec` and writes, every file atomically:

* ``model.json``: what the model is (:meth:`ModelSpec.metadata`, and
  ``derive_seconds``); written last, so a folder with a ``model.json`` is
  complete;
* ``model.py``: numpy source (:func:`model_code`) defining
  ``rhs(t, y, p) -> (X, Y, RATES, INTEGRANDS)`` and ``outputs(t, y, p)``,
  its leaves bound by position: the state ``y`` is the coordinates, the
  speeds, then the integrals; ``p`` the parameters, in declared order;
* ``outputs.txt``: every model term in the one-line form (``X(1,1) = ...``,
  ``RATE(Q) = ...``, definitions, intermediates, outputs);
* ``deck.f``: a double precision FORTRAN SUBROUTINE of the same quantities;
* ``model.c`` (for the C backend only): the whole right-hand side in C
  (:func:`rhs_c`);
* ``program.formac`` and ``effects/``: the script and the effect files run;
* ``summary.json``: entries, terms per entry, operation counts with and
  without CSE per generated function, times, and the cache key.

The cache (:func:`cache_dir`) keeps one folder per key (:func:`model_key`):
the script, its name, each effect file's name and text, the outside
constants, the formac version and :data:`CODEGEN_VERSION`.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import textwrap
import time
from pathlib import Path

from formac.core.canon import num, sym
from formac.core.graph import needed
from formac.core.term import ADD, Term
from formac.errors import FormacEvalError, NoRuleError
from formac.lang.model import ModelSpec, label

__all__ = ["CODEGEN_VERSION", "c_code", "cache_dir", "deck", "deck_code", "derive_model",
           "model_code", "model_key", "rhs_c", "routine_assignments", "write_model"]

CODEGEN_VERSION = "3"  # change it when the files of a model folder change
FILES = ("model.py", "outputs.txt", "deck.f", "program.formac", "summary.json", "model.json")


def cache_dir() -> Path:
    """Where models are cached: ``$FORMAC_CACHE``, else
    ``$XDG_CACHE_HOME/formac``, else ``~/.cache/formac``."""
    if os.environ.get("FORMAC_CACHE"):
        return Path(os.environ["FORMAC_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "formac"


def model_key(text: str, source: str | None, effects=(), constants=None) -> str:
    """The cache key of a script run: sha256 of everything the folder depends on."""
    from formac import __version__

    h = hashlib.sha256()
    parts = [text, source or ""]
    for name, effect in effects:
        parts += [name, effect]
    parts += [f"{k}={v!r}" for k, v in sorted((constants or {}).items())]
    parts += [__version__, CODEGEN_VERSION]
    for part in parts:
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def derive_model(text: str, source: str | None, effects=(), constants=None, folder=None,
                 use_cache: bool = True, backend: str = "numpy") -> Path:
    """Run the script ``text`` (named ``source``) with the effect files
    (``(name, text)`` pairs, in order) and outside constants, and write its
    model folder; return the folder.

    ``folder``: where to write (default: the cache folder of the key).  With
    ``use_cache`` a complete folder of the same key is used as it is.
    ``backend="c"`` also writes ``model.c`` (:func:`rhs_c`); a cached folder
    without it is derived again.  A script that declares no model (no
    DYNAMICS) is a :class:`~formac.errors.FormacEvalError`, as is every error
    of the run.
    """
    from formac.lang.interp import run_script

    effects = [(str(name), effect) for name, effect in effects]
    key = model_key(text, source, effects, constants)
    target = Path(folder) if folder is not None else cache_dir() / key
    c = backend == "c"
    if use_cache and _complete(target, key) and (not c or (target / "model.c").is_file()):
        return target
    t0 = time.perf_counter()
    it = run_script(text, source, out=io.StringIO(), printer="linear", keep_outputs=False,
                    constants=constants, effects=effects)
    spec = it.model_spec()
    seconds = time.perf_counter() - t0
    if spec is None:
        raise FormacEvalError("the script declares no model: it needs DYNAMICS(X, Y) and the "
                              "statements of docs/model.md", source=source, line=1, column=1)
    write_model(spec, target, script=text, effects=effects, seconds=seconds, key=key, c=c)
    return target


def _complete(folder: Path, key: str) -> bool:
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return False
    return summary.get("key") == key and all((folder / f).is_file() for f in FILES)


def _write(path: Path, text: str) -> None:
    from formac.numeric.files import write_atomic

    write_atomic(path, text)


def write_model(spec: ModelSpec, folder, *, script: str = "", effects=(), seconds: float = 0.0,
                key: str = "", c: bool = False) -> dict:
    """Write the files of a model folder for ``spec``; return the summary.
    With ``c``, ``model.c`` too (:func:`rhs_c`; else an old one is removed, as
    are the libraries compiled from it).

    ``model.json`` is removed first and written last: an interrupted write
    leaves no ``model.json``, so the folder is not taken for a complete one.
    """
    folder = Path(folder)
    (folder / "effects").mkdir(parents=True, exist_ok=True)
    (folder / "model.json").unlink(missing_ok=True)
    for old in (folder / "model.c", *folder.glob("model-*.so")):
        old.unlink(missing_ok=True)
    t0 = time.perf_counter()
    code = model_code(spec)
    terms = model_terms(spec)
    _write(folder / "model.py", code.source)
    _write(folder / "outputs.txt", "".join(f"{lhs} = {_linear(v)}\n" for lhs, v in terms))
    _write(folder / "deck.f", deck(spec))
    _write(folder / "program.formac", script)
    names = _effect_files(effects)
    for old in (folder / "effects").iterdir():
        if old.name not in names:
            old.unlink()
    for name, (_, effect) in zip(names, effects, strict=True):
        _write(folder / "effects" / name, effect)
    from formac import __version__

    summary = {
        "key": key,
        "formac_version": __version__,
        "codegen_version": CODEGEN_VERSION,
        "entries": {"X": len(spec.x), "Y": len(spec.y), "rates": len(spec.coordinates),
                    "integrals": len(spec.integrals), "defines": len(spec.defines),
                    "intermediates": len(spec.intermediates), "outputs": len(spec.outputs)},
        "terms": {lhs: _terms(v) for lhs, v in terms},
        "operations": {name: {"cse": cse.as_dict(), "plain": plain.as_dict()}
                       for name, (cse, plain) in code.ops.items()},
        "derive_seconds": seconds,
        "codegen_seconds": time.perf_counter() - t0,
    }
    if c:
        t0 = time.perf_counter()
        source, (with_cse, plain) = rhs_c(spec)
        _write(folder / "model.c", source)
        summary["operations"]["model.c"] = {"cse": with_cse.as_dict(), "plain": plain.as_dict()}
        summary["c_codegen_seconds"] = time.perf_counter() - t0
    _write(folder / "summary.json", json.dumps(summary, indent=2) + "\n")
    meta = spec.metadata() | {"derive_seconds": seconds}
    _write(folder / "model.json", json.dumps(meta, indent=2) + "\n")
    return summary


def _linear(t: Term) -> str:
    from formac.printing.linear import linear

    return linear(t)


def _terms(t: Term) -> int:
    """The number of terms of a value (1 for a value that is no sum)."""
    if t.head is not ADD:
        return 1
    return len(t.args[1]) + (t.args[0] != 0)


def _effect_files(effects) -> list[str]:
    """The file names of the effect files in ``effects/``: their own, made unique."""
    names: list[str] = []
    for k, (name, _) in enumerate(effects, 1):
        base = Path(name).name or f"effect{k}.formac"
        names.append(base if base not in names else f"{k}_{base}")
    return names


def model_terms(spec: ModelSpec) -> list[tuple[str, Term]]:
    """Every term of the model with its label, in the order of ``outputs.txt``:
    definitions, intermediates, X, Y, rates (``RATE(Q)``, the integrals' too),
    outputs."""
    xname, yname = spec.arrays
    out = [(label(d), v) for d, v in spec.defines]
    out += [(label(m), v) for m, v in spec.intermediates]
    out += [(f"{xname}({i},{k})", v) for (i, k), v in sorted(spec.x.items())]
    out += [(f"{yname}({i})", v) for i, v in sorted(spec.y.items())]
    out += [(f"RATE({label(q)})", r) for q, r in (*spec.coordinates, *spec.integrals)]
    out += [(label(o), v) for o, v in spec.outputs]
    return out


def _list(title: str, names) -> list[str]:
    text = f"{title}: " + ", ".join(names) if names else f"{title}: none"
    return textwrap.wrap(text, 88, subsequent_indent="    ", break_on_hyphens=False) or [text]


def model_code(spec: ModelSpec):
    """The generated numpy module of ``spec``
    (:class:`formac.printing.numpy_code.Module`): ``rhs`` and ``outputs``."""
    from formac.printing.numpy_code import Function, Result, module

    bindings: dict[Term, str] = {}
    if spec.time is not None:
        bindings[spec.time] = "t"
    state = spec.state
    for i, name in enumerate(state):
        bindings[name] = f"y[{i}]"
    for k, (p, _) in enumerate(spec.parameters):
        bindings[p] = f"p[{k}]"
    n, nq, ni = len(spec.speeds), len(spec.coordinates), len(spec.integrals)
    xname, yname = spec.arrays
    rhs = Function("rhs", ("t", "y", "p"), (
        Result("X", (n, n), dict(spec.x)),
        Result("Y", (n,), {(i,): v for i, v in spec.y.items()}),
        Result("RATES", (nq,), {(i,): r for i, (_, r) in enumerate(spec.coordinates, 1)}),
        Result("INTEGRANDS", (ni,), {(i,): v for i, (_, v) in enumerate(spec.integrals, 1)}),
    ), batch="y[0]", doc=f"(X, Y, RATES, INTEGRANDS) at time t, state y, parameters p: "
                         f"{xname}*UDOT = {yname} over the speeds.")
    outputs = Function("outputs", ("t", "y", "p"), tuple(
        Result(f"OUT{k}", (), {(): o}) for k, (o, _) in enumerate(spec.outputs, 1)),
        batch="y[0]", doc="The outputs at time t, state y, parameters p, in declared order.")
    doc = [f"{spec.name}: the model of {spec.source or 'a script'}, generated by formac "
           "(numpy, CSE).", "",
           "rhs(t, y, p) -> (X, Y, RATES, INTEGRANDS)",
           f"outputs(t, y, p) -> ({', '.join(label(o) for o, _ in spec.outputs)})", ""]
    doc += _list("State y", [f"y[{i}] {label(x)}" for i, x in enumerate(state)])
    doc += _list("Parameters p", [f"p[{k}] {label(x)}" for k, (x, _) in
                                  enumerate(spec.parameters)])
    doc += [f"Time t: {label(spec.time)}" if spec.time is not None else "Time t: unused"]
    return module([rhs, outputs], bindings, spec.computed, doc="\n".join(doc) + "\n", cse=True)


def routine_assignments(spec: ModelSpec) -> list:
    """The assignments of the model's one routine (the FORTRAN deck, the C
    function): definitions, intermediates, X, Y, rates (``RATE(i)``)."""
    xname, yname = spec.arrays
    assignments = list(spec.computed)
    assignments += [(sym(xname, ik), v) for ik, v in sorted(spec.x.items())]
    assignments += [(sym(yname, (i,)), v) for i, v in sorted(spec.y.items())]
    assignments += [(sym("RATE", (i,)), r) for i, (_, r) in
                    enumerate((*spec.coordinates, *spec.integrals), 1)]
    return assignments


def deck(spec: ModelSpec) -> str:
    """The FORTRAN deck (a double precision SUBROUTINE, CSE) of the model's
    definitions, intermediates, X, Y, rates (``RATE(i)``) and outputs."""
    return deck_code(spec)[0]


def deck_code(spec: ModelSpec):
    """``(deck, (with CSE, without CSE))``: :func:`deck` and its operation
    counts (:class:`formac.printing.cse.OpCount`)."""
    from formac.printing import fortran

    assignments = routine_assignments(spec)
    # (who keeps its name on a clash: the state, the parameters, what is
    # assigned, then the time: a torque T(K) stays T, the time T is T_2)
    leaves = [*spec.state, *(p for p, _ in spec.parameters), *(lhs for lhs, _ in assignments),
              *(spec.time,) * (spec.time is not None)]
    return fortran.generate(assignments, name=_routine_name(spec, "fortran", "MODEL"),
                            double=True, cse=True, overrides=_fortran_names(leaves),
                            single=True)


def c_code(spec: ModelSpec):
    """``(source, (with CSE, without CSE))``: a C function (CSE) of the same
    assignments as :func:`deck`, and its operation counts."""
    from formac.printing import c

    return c.generate(routine_assignments(spec), name=_routine_name(spec, "c", "model"),
                      cse=True)


#: The fixed part of ``model.c``: the solve of ``X*UDOT = Y`` over the free
#: speeds and the value of the first-order system (see :func:`rhs_c`).
_C_FINISH = """\
/* The speeds' derivatives from X*UDOT = Y over the k free speeds free[0..k-1]
   (the locked ones' are 0), then the value of the first-order system: the
   coordinates' rates, the speeds' derivatives, the integrands rows[0..nrows-1].
   Returns 0; the 1-based pivot that failed (Cholesky of -X: -X is not positive
   definite; LU with partial pivoting: a zero pivot); -1 when X or Y is not
   finite; -2 when the value is not finite.  *sign is the sign of det X (LU). */
static int formac_finish(double X[NS][NS], const double Y[NS], const double *rate,
                         const int *free, int k, const int *rows, int nrows, double *out,
                         int *sign)
{
    double A[NS][NS], b[NS], x[NS];
    int i, j, m, info = 0;
    double total = 0.0;
    for (i = 0; i < k; i++) {
        for (j = 0; j < k; j++)
            A[i][j] = X[free[i]][free[j]];
        b[i] = Y[free[i]];
    }
    *sign = 1;
#if SPD
    /* -A = L L' (L in the lower triangle of A), then L z = -b, L' x = z */
    for (j = 0; j < k && !info; j++) {
        double d = -A[j][j];
        for (m = 0; m < j; m++)
            d -= A[j][m] * A[j][m];
        if (!(d > 0.0)) {
            info = j + 1;
            break;
        }
        d = sqrt(d);
        A[j][j] = d;
        for (i = j + 1; i < k; i++) {
            double s = -A[i][j];
            for (m = 0; m < j; m++)
                s -= A[i][m] * A[j][m];
            A[i][j] = s / d;
        }
    }
    if (!info) {
        for (i = 0; i < k; i++) {
            double s = -b[i];
            for (m = 0; m < i; m++)
                s -= A[i][m] * x[m];
            x[i] = s / A[i][i];
        }
        for (i = k - 1; i >= 0; i--) {
            double s = x[i];
            for (m = i + 1; m < k; m++)
                s -= A[m][i] * x[m];
            x[i] = s / A[i][i];
        }
    }
#else
    /* P A = L U (in place, rows swapped in A and b), then U x = L^-1 P b */
    for (j = 0; j < k && !info; j++) {
        int piv = j;
        double big = fabs(A[j][j]);
        for (i = j + 1; i < k; i++)
            if (fabs(A[i][j]) > big) {
                big = fabs(A[i][j]);
                piv = i;
            }
        if (A[piv][j] == 0.0) {
            info = j + 1;
            break;
        }
        if (piv != j) {
            for (m = 0; m < k; m++) {
                double s = A[j][m];
                A[j][m] = A[piv][m];
                A[piv][m] = s;
            }
            double s = b[j];
            b[j] = b[piv];
            b[piv] = s;
            *sign = -*sign;
        }
        if (A[j][j] < 0.0)
            *sign = -*sign;
        for (i = j + 1; i < k; i++) {
            double l = A[i][j] / A[j][j];
            for (m = j + 1; m < k; m++)
                A[i][m] -= l * A[j][m];
            b[i] -= l * b[j];
        }
    }
    if (!info)
        for (i = k - 1; i >= 0; i--) {
            double s = b[i];
            for (m = i + 1; m < k; m++)
                s -= A[i][m] * x[m];
            x[i] = s / A[i][i];
        }
#endif
    if (info) {
        for (i = 0; i < k; i++) {
            total += Y[free[i]];
            for (j = 0; j < k; j++)
                total += X[free[i]][free[j]] - X[free[i]][free[j]];
        }
        return isfinite(total) ? info : -1;
    }
    for (i = 0; i < NQ; i++)
        out[i] = rate[i];
    for (i = 0; i < NS; i++)
        out[NQ + i] = 0.0;
    for (i = 0; i < k; i++)
        out[NQ + free[i]] = x[i];
    for (i = 0; i < nrows; i++)
        out[NQ + NS + i] = rate[NQ + rows[i]];
    for (i = 0; i < NQ + NS + nrows; i++)
        total += out[i];
    return isfinite(total) ? 0 : -2;
}
"""


def rhs_c(spec: ModelSpec, cse: bool = True):
    """``(source, (with CSE, without CSE))``: ``model.c``, the whole right-hand
    side of the first-order system as one C translation unit (the C backend of
    :mod:`formac.numeric.compiled`), and the operation counts of its terms.

    It defines ``int formac_rhs(double t, const double *y, const double *p,
    const int *free, int k, const int *rows, int nrows, double *out, int
    *sign, struct formac_w *w)``: the definitions and intermediates, X, Y and
    the rates (each computed once, into the workspace ``w``; shared
    subexpressions as temporaries: :func:`formac.printing.c.block`), then
    the solve of ``X*UDOT = Y`` and the value ``out``; and ``formac_dims``
    (speeds, coordinates, integrals, the doubles of ``w``).  ``cse=False``
    leaves the sharing of subexpressions to the compiler, within each of the
    functions it is split into.  The state ``y``
    and the parameters ``p`` are read by position, as in ``model.py``."""
    from formac.printing import c
    from formac.printing.cse import comment_lines

    ns, nq, ni = len(spec.speeds), len(spec.coordinates), len(spec.integrals)
    overrides = {x: f"y({i})" for i, x in enumerate(spec.state, 1)}
    overrides |= {q: f"p({k})" for k, (q, _) in enumerate(spec.parameters, 1)}
    if spec.time is not None:
        overrides[spec.time] = "t"
    zero = num(0)
    assignments = [(sym("X_", (i, k)), spec.x.get((i, k), zero))
                   for i in range(1, ns + 1) for k in range(1, ns + 1)]
    assignments += [(sym("Y_", (i,)), spec.y.get(i, zero)) for i in range(1, ns + 1)]
    rates = [r for _, r in (*spec.coordinates, *spec.integrals)]
    assignments += [(sym("RATE_", (i,)), r) for i, r in enumerate(rates, 1)]
    used = needed([v for _, v in assignments], dict(spec.computed))
    assignments = [(m, v) for m, v in spec.computed if m in used] + assignments
    b = c.block(assignments, "double t, const double *restrict y, const double *restrict p",
                "t, y, p", name="formac_w", cse=cse, overrides=overrides, single=True)
    unbound = [leaf for v in b.variables if not v.output and v.ident not in ("y", "p", "t")
               for leaf in v.leaves.values()]
    if unbound:
        raise NoRuleError(f"{unbound[0]} is neither a state, a parameter, the time nor "
                          "computed by the model")
    lines = [f"/* {spec.name}: the right-hand side of the model of {spec.source or 'a script'},",
             f"   generated by formac (C{', CSE' if cse else ''}): X*UDOT = Y solved in C. */",
             "#include <math.h>", "",
             f"#define NS {ns}", f"#define NQ {nq}", f"#define NI {ni}",
             f"#define SPD {int(bool(spec.spd))}", "", _C_FINISH, *b.struct, "",
             "/* speeds, coordinates, integrals, and the doubles of the workspace w */",
             "const int formac_dims[4] = {NS, NQ, NI, (int)(sizeof(struct formac_w) / "
             "sizeof(double))};", ""]
    for f in b.functions:
        lines += [f.rstrip("\n"), ""]
    lines += ["int formac_rhs(double t, const double *y, const double *p, const int *free, int k,",
              "               const int *rows, int nrows, double *out, int *sign, "
              "struct formac_w *w)", "{"]
    lines += b.calls
    ops = b.ops
    for title, text in comment_lines(*(ops if cse else ops[::-1]), cse=cse):
        lines += [f"    /* {title}", f"         {text} */"]
    lines += [f"    return formac_finish(w->X_, w->Y_, {'w->RATE_' if rates else '0'}, free, "
              "k, rows, nrows, out, sign);", "}"]
    return "\n".join(lines) + "\n", ops


def _routine_name(spec: ModelSpec, target: str, default: str) -> str:
    from formac.printing.names import Namer

    name = spec.name.upper() if target == "fortran" else spec.name.lower()
    try:
        return Namer(target).check(name)
    except NoRuleError:
        return default


def _fortran_names(leaves) -> dict:
    """FORTRAN names for the leaves whose own names clash once folded to upper
    case or used with two shapes (a torque ``T(K)`` and the time ``T``), or
    are not legal: ``T_2``, ``V``, ... (leaves listed first keep theirs)."""
    from formac.printing.fortran import element
    from formac.printing.names import Namer

    namer = Namer("fortran")
    out: dict = {}
    rank: dict[str, int] = {}
    owner: dict = {}
    done: set = set()
    for t in leaves:
        if t in done:
            continue
        done.add(t)
        name, idx = t.args
        try:
            base = namer.check(name)
        except NoRuleError:
            base = "V"
        ident, k = base, 1
        while rank.get(ident, len(idx)) != len(idx) or owner.get((ident, idx), t) is not t:
            k += 1
            ident = f"{base[:27]}_{k}"
        rank[ident] = len(idx)
        owner[(ident, idx)] = t
        if ident != name:
            out[t] = element(ident, idx)
    return out

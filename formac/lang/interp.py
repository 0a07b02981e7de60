"""The interpreter: runs a parsed ``.formac`` script statement by statement.

:class:`Interpreter` is a :class:`~formac.lang.evaluate.Resolver` (so it
decides what names mean inside expressions) that also executes statements.
It owns a session's state:

* ``bindings``: FORMAC variables, ``Term`` (a SYM) -> value ``Term``.  An
  unbound name is an atom: it stands for itself.  A name whose sum grows in
  place (``LET(V = V + e)``: :meth:`Interpreter._accumulate`) is bound to
  its sum when it is read, ATOMIZEd or SAVEd, and at the end of a run.
* ``pli``: PL/I variables (DO-loop counters), ``str`` -> ``int``, a separate
  namespace; ``LET(J="J")`` imports one into FORMAC as an exact constant.
* ``procs``: F_PROCEDURE definitions, known before the script starts (as in
  PL/I); a call binds the parameters in a local frame, runs the body and
  returns the value of F_RETURN.  A name declared by F_FUNCTION but never
  defined is an error when it is called.
* ``rules``: the DIFF/CHAIN declarations, used by every DERIV.
* SAVEd values: appended to the run's work file (a temporary file) as their
  one-line form, dropped from memory, and read back (``formac.parse``) the
  next time the name is used (``saved`` maps a name to its place in the
  file).  :meth:`Interpreter.close` removes the file.
* ``outputs``: every PRINT_OUT and PUNCH_F item, in order, as
  ``(lhs_text, Term)``, so results stay available after the script ATOMIZEs
  them; ``punched`` holds the PUNCH_F ones and ``cards`` their FORTRAN cards.
* ``model``: what the model statements declared
  (:class:`~formac.lang.model.ModelBuilder`); :meth:`Interpreter.model_spec`
  resolves it at the end of the run.  In a script with model statements every
  ATOMIZEd value is kept (``atomized_values``): the model may need it.
* ``outside``: values set from outside the script (``constants``): a plain
  assignment ``N = 4`` of such a name keeps the outside value, and a
  PARAMETER of such a name is a constant of the derivation.
* ``effects``: the effect files of the run; ``APPLY(P)`` runs the part ``P``
  of each, in order, in the script's scope.

Output: PRINT_OUT writes ``NAME = value`` (the value alone for an
expression; ``NAME =`` for an ATOMIZEd name, the paper's "null string"), in
the 2-D layout, on one line, or as a LaTeX ``align*`` display.
``PUT SKIP(n)`` leaves ``n - 1`` blank lines in the 2-D style and nothing in
the linear and LaTeX ones.

Trace (``trace=True``, ``formac run --trace``): before each value a statement
assigns, a line ``FILE:LINE: text`` gives the statement's text (blanks and
line breaks squeezed to one blank, wrapped to the width), then the value is shown
as PRINT_OUT would show it; DO passes (``DO J = 2``), DIFF rules, SAVE,
ATOMIZE and PUNCH_F are traced too.  With the LaTeX printer the text lines are
LaTeX comments (``% ...``), so the output still compiles.

Errors are :class:`~formac.errors.FormacError` located at the expression or
statement that caused them (``FILE:LINE:COLUMN: message``).
"""

from __future__ import annotations

import bisect
import difflib
import math
import os
import sys
import weakref
from fractions import Fraction

from formac.core.canon import SumBuilder, add_seq, fn, neg, num, sym
from formac.core.functions import FUNCTIONS
from formac.core.term import IMPL, NUM, SYM, Term, acyclic, promote_survivors
from formac.errors import FormacError, FormacEvalError, UnknownFunctionError
from formac.lang import ast
from formac.lang.evaluate import OPERATION_TABLE, Resolver, run
from formac.lang.expr import Expr
from formac.lang.model import ModelBuilder, ModelSpec
from formac.lang.names import CALLABLE_NAMES
from formac.lang.parser import parse_effects, parse_program
from formac.lang.workfile import WorkFile
from formac.ops.deriv import ChainRules
from formac.printing.linear import linear

__all__ = ["MAX_CALL_DEPTH", "MAX_SUBSCRIPT", "PRINTERS", "Interpreter", "plain_assigned",
           "run_script"]

PRINTERS = ("2d", "linear", "latex")  # the PRINT_OUT styles
MAX_SUBSCRIPT = 32767  # PL/I FIXED BINARY(15): the largest subscript
MAX_CALL_DEPTH = 20  # F_PROCEDURE calls nested deeper than this are an error


class _Return(Exception):  # control flow, not an error
    """F_RETURN(value): unwinds to the procedure call."""

    def __init__(self, value: Term) -> None:
        self.value = value


class _PliResolver(Resolver):
    """PL/I integer expressions (DO bounds, PUT SKIP(n)): loop variables and
    integer literals only."""

    def __init__(self, pli: dict[str, int]) -> None:
        super().__init__()
        self.pli = pli  # the interpreter's own dict (not the interpreter: no cycle)
        self.operations = {}  # (no operation in a PL/I expression: ref says so)

    def lookup(self, name: Term) -> Term:
        text = name.args[0]
        if name.args[1] or text not in self.pli:
            raise FormacEvalError(f"{text} is not a PL/I variable (a PL/I integer expression "
                                  "may use integers and DO-loop variables)")
        return num(self.pli[text])

    def ref(self, name, sizes, literal, groups, iargs, pos):
        if sizes or iargs is not None:
            raise FormacEvalError(f"{name}(...) is not allowed in a PL/I integer expression")
        return self.lookup(sym(name))

    def string(self, text: str, pos: int) -> Term:
        raise FormacEvalError("a string is not allowed in a PL/I integer expression")


_MODEL_NODES = (ast.ModelList, ast.Dynamics, ast.Quaternion, ast.Time)
_WITH_ITEMS = (ast.Let, ast.ModelList)  # (tuples: a union would be built at every test)
_BLOCKS = (ast.MainProcedure, ast.Effect)


def _static_info(body) -> tuple[set, set, list, bool]:
    """Names used as subscripted LET/DIFF or model-statement targets, DO-loop
    variables, the F_PROCEDURE definitions of a program body (an
    explicit-stack walk), and whether it has model statements."""
    arrays: set = set()
    loops: set = set()
    procs: list = []
    model = False
    stack = list(body)
    while stack:
        st = stack.pop()
        if isinstance(st, _WITH_ITEMS):
            for item in st.items:
                if item.target.subscripts:
                    arrays.add(item.target.name)
            model = model or type(st) is ast.ModelList
        elif isinstance(st, ast.Do):
            loops.add(st.var)
            stack.extend(st.body)
        elif isinstance(st, _BLOCKS):
            stack.extend(st.body)
        elif isinstance(st, ast.FProcedure):
            procs.append(st)
            stack.extend(st.body)
        elif not model and isinstance(st, _MODEL_NODES):
            model = True
    procs.sort(key=lambda p: p.pos)
    return arrays, loops, procs, model


def plain_assigned(program: ast.Program) -> list[str]:
    """The PL/I variables a program assigns plainly (``N = 4;``), in order of
    appearance: the names a run may be given from outside as constants."""
    found: dict[str, int] = {}
    stack = list(program.body)
    while stack:
        st = stack.pop()
        if isinstance(st, ast.PliAssign):
            found.setdefault(st.name, st.pos)
        elif isinstance(st, ast.Do | ast.FProcedure | ast.MainProcedure | ast.Effect):
            stack.extend(st.body)
    return sorted(found, key=found.get)


class _Values(dict):
    """What each name stands for, as :meth:`Interpreter.lookup` finds it: a
    cache that the interpreter keeps in step with its bindings, frames and
    SAVEs (each change there drops or sets the entries it affects).  A name
    not in it is looked up the long way and then kept.  (It holds a weak
    reference to its interpreter: the interpreter's state has no cycles.)"""

    __slots__ = ("owner",)

    def __missing__(self, name: Term) -> Term:
        v = self.owner()._lookup(name)
        self[name] = v
        return v


class Interpreter(Resolver):
    """A FORMAC session: run scripts (or REPL statements) against one state.

    Parameters
    ----------
    printer : {"2d", "linear", "latex"}
        How PRINT_OUT shows values: the paper's 2-D style, one re-readable
        line per value, or a LaTeX display per value.
    width : int
        Line width of the 2-D and LaTeX printers, and of the trace.
    out : file-like, optional
        Where PRINT_OUT, PUT SKIP and --trace write (default ``sys.stdout``).
    trace : bool
        Show each statement's text and the values it assigns, step by step
        (see the module docstring).
    max_steps : int, optional
        Stop with an error after this many statements and loop iterations
        (a guard for generated or fuzzed scripts); unlimited by default.
    echo : bool
        Show the value of every LET item as it is assigned (the REPL does),
        except the import of a loop variable (``LET(J="J")``) and the LETs
        inside an F_PROCEDURE; echoed values are not recorded in ``outputs``.
    show_cards : bool
        Write the FORTRAN cards of each PUNCH_F to ``out`` as it runs (the
        REPL does, having no deck file).
    make_cards : bool
        Kept for compatibility: the FORTRAN cards of the PUNCH_F statements
        (``cards``) are made when first asked for, from the ``punched`` pairs.
    keep_outputs : bool
        Record every PRINT_OUT and PUNCH_F value in ``outputs`` (and
        ``printed``), so results stay available after the script ATOMIZEs
        them.  ``False`` keeps memory bounded on long scripts (an ATOMIZEd or
        SAVEd value printed earlier can then be freed); ``punched`` is kept
        either way, for the deck.  ``formac run`` passes ``False``.
    constants : mapping of str to number, optional
        Values from outside the script (``--set N=6``, a scene's
        ``[constants]``): an integer is a PL/I variable from the start; a
        plain assignment ``N = 4`` of the name keeps the outside value; a
        PARAMETER whose label (``"MB"``, ``"BETA(1)"``) is given becomes a
        constant of the derivation.  A constant whose name neither the script
        nor an effect file mentions is an error at the end of the run
        (:meth:`finish`).
    effects : sequence of (str, str), optional
        Effect files ``(source name, text)``: ``APPLY(P)`` runs the part ``P``
        of each, in the order given.  A part the script never applies is an
        error at the end of the run.

    Examples
    --------
    >>> it = Interpreter(printer="linear")
    >>> it.run_text("LET(X1 = C*(A+B)**3; X2 = EXPAND(X1)); PRINT_OUT(X2);", "<doc>")
    X2 = 3*A*B**2*C+3*A**2*B*C+A**3*C+B**3*C
    >>> it.close()
    """

    values_type = _Values  # what names stand for, kept (see _Values)

    def __init__(self, *, printer: str = "2d", width: int = 72, out=None, trace: bool = False,
                 max_steps: int | None = None, echo: bool = False,
                 make_cards: bool = True, keep_outputs: bool = True,
                 show_cards: bool = False, constants=None, effects=()) -> None:
        super().__init__("", None, set(), ChainRules())
        if printer not in PRINTERS:
            raise ValueError(f"`printer` must be one of {', '.join(PRINTERS)}, not {printer!r}")
        self.printer = printer
        self.width = width
        self.out = out
        self.trace = trace
        self.max_steps = max_steps
        self.echo = echo
        self.show_cards = show_cards
        self.make_cards = make_cards
        self.keep_outputs = keep_outputs
        self.steps = 0
        self.bindings: dict[Term, Term] = {}
        # names whose sums grow in place (LET(V = V + e)): name -> [SumBuilder, the
        # term it last built, or None once more was added]; see exec_let_item
        self._sums: dict[Term, list] = {}
        self.pli: dict[str, int] = {}
        self.procs: dict[str, tuple] = {}
        self.declared: set[str] = set()
        self.operations = dict(OPERATION_TABLE)  # less those declared F_FUNCTIONs
        self.arrays: set[str] = set()
        self.loop_vars: set[str] = set()
        self.frames: list[dict[Term, Term]] = []
        self.atomized: set[Term] = set()
        self.saved: dict[Term, str] = {}
        self._saved_refs: dict = {}
        self.outputs: list[tuple[str | None, Term]] = []
        self.printed: list[tuple[str | None, Term]] = []
        self.punched: list[tuple[str, Term]] = []
        self._cards: list[str] | None = None
        self.workfile = WorkFile()  # where SAVE puts values
        self._nsaved = 0
        self._last_text: tuple | None = None
        self._names: dict = {}  # name or (name, idx) -> its term
        self.subscripted_terms: dict = {}  # (name, *subscript terms) -> its term (names that
        # are not functions: emptied when a function is declared or defined)
        self.implicit_terms: dict = {}  # an implicit function's reference -> its term
        self._fn_calls: dict = {}  # (function, *arguments) -> its term, for names,
        # numbers and implicit functions as arguments (so it stays small)
        self._labels: dict[Term, str] = {}  # name -> its printed form
        self._labelled: dict[str, Term] = {}  # printed form -> its name
        self._texts: dict = {}  # (script text, offset) -> a statement's text, for the trace
        self._tokens: tuple = (None, [], [])  # (script text, its tokens, their offsets)
        self.outside = _outside_values(constants)
        self.pli.update({k: v for k, v in self.outside.items() if type(v) is int})
        self._pli = _PliResolver(self.pli)
        self._scripts: list[str] = []  # the scripts run, and the effect files
        self.model = ModelBuilder()
        self.atomized_values: dict[Term, Term] = {}  # name -> its value when ATOMIZEd
        self._keep_atomized = False  # (set by load for a script with model statements)
        self._spec: ModelSpec | bool | None = False  # False: not resolved yet
        self.effects: list[tuple[ast.Program, dict[str, ast.Effect]]] = []
        self.applied: set[str] = set()
        for source, text in effects:
            program = parse_effects(text, source)
            self._scripts.append(text)
            self.load(program)
            self.effects.append((program, {part.name: part for part in program.body}))

    # -- the session ----------------------------------------------------------------
    def close(self) -> None:
        """Remove the SAVE work file; SAVEd values not read back yet are lost
        (the interpreter stays usable)."""
        self.workfile.close()
        self.saved.clear()
        self._saved_refs.clear()

    def __enter__(self) -> Interpreter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def write(self, text: str) -> None:
        (self.out if self.out is not None else sys.stdout).write(text)

    def load(self, program: ast.Program) -> None:
        """Learn a program's procedures and names (before running it)."""
        arrays, loops, procs, model = _static_info(program.body)
        self.arrays |= arrays
        self.loop_vars |= loops
        self._keep_atomized |= model
        if not program.subscripted <= self.subscripted:
            self.subscripted |= program.subscripted
            self.implicit_terms.clear()  # Q(1).(T) may now read as the function Q(1)
        for p in procs:
            where = (program.src, program.source)
            if p.name in self.procs and self.procs[p.name][0] is not p:
                raise self._at(FormacEvalError(f"F_PROCEDURE {p.name} is already defined"),
                               p.pos, *where)
            if p.name in CALLABLE_NAMES:
                raise self._at(FormacEvalError(f"{p.name} is a built-in function and cannot be "
                                               "an F_PROCEDURE"), p.pos, *where)
            self.procs[p.name] = (p, *where)
            self.subscripted_terms.clear()

    def run(self, program: ast.Program) -> None:
        """Load and execute ``program``."""
        self.src, self.source = program.src, program.source
        self.model.main = program.source
        self._scripts.append(program.src)
        self.load(program)
        self._run_body(program.body)

    @acyclic  # terms form no cycles, nor does the interpreter's state
    def _run_body(self, body) -> None:
        try:
            self.exec_block(body)
        finally:
            self._settle_sums()
        promote_survivors()

    def run_text(self, text: str, source: str | None = None) -> None:
        """Parse and run script text."""
        self.run(parse_program(text, source))

    def values(self) -> dict[str, Term]:
        """The last printed or punched value of every named output."""
        return {k: v for k, v in self.outputs if k is not None}

    # -- the end of the run -----------------------------------------------------------
    def finish(self) -> ModelSpec | None:
        """End the run: every effect part must have been applied and every
        outside constant named by the script or an effect file; then the
        model is resolved (see :mod:`formac.lang.model`).  Returns
        :meth:`model_spec`.  Call it before :meth:`close` (SAVEd values are
        read back from the work file)."""
        if self._spec is not False:
            return self._spec
        self._settle_sums()
        for program, parts in self.effects:
            for name, part in parts.items():
                if name not in self.applied:
                    raise self._at(FormacEvalError(f"effect {program.source}: the script has "
                                                   f"no APPLY({name})"),
                                   part.pos, program.src, program.source)
        used = self._named(self.outside)
        unused = sorted(set(self.outside) - used)
        if unused:
            raise FormacEvalError(
                f"the script never uses the outside value{'s' if len(unused) > 1 else ''} of "
                f"{', '.join(unused)} (a plain assignment such as {unused[0]} = 4, a DO bound "
                "or a PARAMETER uses one)")
        self._spec = self.model.spec(
            self.final_value, self.atomized_values, source=self.source,
            effects=[program.source for program, _ in self.effects],
            constants={k: self.outside[k] for k in sorted(used)})
        return self._spec

    def _named(self, labels) -> set[str]:
        """The labels (``N``, ``BETA(1)``) whose names the scripts run or the
        effect files mention (as a name, or a string ``"N"``)."""
        from formac.lang.lexer import tokenize

        if not labels:
            return set()
        names = {t.text for text in self._scripts for t in tokenize(text)
                 if t.kind == "NAME" or t.kind == "STR"}
        return {k for k in labels if k.split("(")[0] in names}

    def model_spec(self) -> ModelSpec | None:
        """The model the script declares, resolved at the end of the run
        (:class:`~formac.lang.model.ModelSpec`); None if it declares none (a
        script without DYNAMICS)."""
        return self.finish()

    def final_value(self, name: Term) -> Term | None:
        """The value of ``name`` at the end of the run, else the value it had
        when it was last ATOMIZEd; None if it never had one."""
        if name in self.bindings or name in self.saved:
            return self.lookup(name)
        return self.atomized_values.get(name)

    # -- name resolution (Resolver hooks) -----------------------------------------------
    def lookup(self, name: Term) -> Term:
        return self.values_of[name]

    def _lookup(self, name: Term) -> Term:
        """What ``name`` stands for: a parameter of the current call, a bound
        value, a SAVEd value read back, or the atom itself."""
        if self.frames:
            v = self.frames[-1].get(name)
            if v is not None:
                return v
        if self._sums and name in self._sums:
            return self._sum_value(name)
        v = self.bindings.get(name)
        if v is not None:
            return v
        if name in self.saved:
            return self._restore(name)
        return name

    def name_value(self, name: str) -> Term:
        return self.values_of[self.name_term(name)]

    def string(self, text: str, pos: int) -> Term:
        if text not in self.pli:
            raise FormacEvalError(f'"{text}" names no PL/I variable (LET(J="J") imports the '
                                  "value of the DO-loop variable J)")
        return num(self.pli[text])

    def is_callable(self, name: str) -> bool:
        return name in CALLABLE_NAMES or name in self.procs or name in self.declared

    def user_call(self, name: str, args: list, pos: int):
        proc = self.procs.get(name)
        if proc is None:
            if name in self.declared:
                raise FormacEvalError(f"F_FUNCTION({name}) has no F_PROCEDURE {name}")
            return None
        return self._call(proc, args, pos)

    def ref(self, name, sizes, literal, groups, iargs, pos):
        if iargs is None:  # the common cases first, as the base class would do them
            if not sizes:
                return self.name_value(name)
            if not self.is_callable(name):
                return self.lookup(self.subscripted_name(name, groups[0]))
        else:  # an implicit function: remembered by its name, subscripts and arguments
            key = (name, sizes, literal, *[x for g in groups for x in g], None, *iargs)
            t = self.implicit_terms.get(key)
            if t is None:
                if len(sizes) == 2 or (len(sizes) == 1 and not (
                        literal[0] and len(groups[0]) == len(iargs)
                        and name not in self.subscripted)):
                    self._check_subscripts(name, groups[0])
                t = self.implicit_terms[key] = super().ref(name, sizes, literal, groups, iargs, pos)
            return t
        return super().ref(name, sizes, literal, groups, iargs, pos)

    def ref1(self, name, sizes, literal, args, pos):
        # (a compiled reference has looked in subscripted_terms and operations
        # already: what reaches here missed there)
        if self.is_callable(name):
            if name in FUNCTIONS and name not in self.declared:  # what call() would do
                key = (name, *args)
                t = self._fn_calls.get(key)
                if t is None:
                    t = fn(name, *args)
                    if all(a.head is SYM or a.head is IMPL or a.head is NUM for a in args):
                        self._fn_calls[key] = t  # SIN(Q.(T)): the same every time
                return t
            return self.call(name, args, pos)
        return self.values_of[self.subscripted_name(name, args)]

    def subscripted_name(self, name: str, args, array: bool = False) -> Term:
        """The term of ``name(args)`` for subscript values ``args`` (terms),
        remembered by the subscript terms themselves (interned numbers), so a
        loop that names ``X(J,K)`` again and again checks each subscript once."""
        key = (name, *args)
        t = self.subscripted_terms.get(key)
        if t is None:
            t = self.name_term(name, self._check_subscripts(name, args, array))
            self.subscripted_terms[key] = t
        return t

    def name_term(self, name: str, idx: tuple = ()) -> Term:
        """``sym(name, idx)``, remembered: a script names the same few names
        thousands of times."""
        key = (name, idx) if idx else name
        t = self._names.get(key)
        if t is None:
            t = self._names[key] = sym(name, idx)
        return t

    def _check_subscripts(self, name: str, group, array: bool = False) -> tuple[int, ...]:
        """The integer subscripts of ``name``; errors say whether the name looks
        like an unknown function or a subscripted name with a bad subscript."""
        idx = []
        for x in group:
            if x.head is NUM and type(x.args[0]) is int:
                v = x.args[0]
                if not 0 <= v <= MAX_SUBSCRIPT:
                    raise FormacEvalError(f"subscript {v} of {name} is out of range "
                                          f"(0 to {MAX_SUBSCRIPT})")
                idx.append(v)
                continue
            loop_var = x.head is SYM and not x.args[1] and x.args[0] in self.loop_vars
            if not (array or name in self.arrays or loop_var):
                raise UnknownFunctionError(
                    f"unknown function {name}{self._did_you_mean(name)} (if {name} is a "
                    f"subscripted name, its subscript must be an integer, got {x})")
            hint = ""
            if loop_var:
                hint = (f' (a loop variable must be imported first: '
                        f'LET({x.args[0]}="{x.args[0]}"))')
            raise FormacEvalError(f"a subscript of {name} must be an integer, got {x}{hint}")
        return tuple(idx)

    def _did_you_mean(self, name: str) -> str:
        """``"; did you mean SIN?"`` for a name close to a function this session
        knows (built-in or F_PROCEDURE), or nothing."""
        known = sorted(CALLABLE_NAMES | set(self.procs) | self.declared)
        if name.upper() in known:
            return f"; did you mean {name.upper()}? (function names are upper case)"
        close = difflib.get_close_matches(name.upper(), known, n=1, cutoff=0.6)
        return f"; did you mean {close[0]}?" if close else ""

    # -- helpers --------------------------------------------------------------------
    def _at(self, err: FormacError, pos: int, src: str | None = None,
            source: str | None = None) -> FormacError:
        if err.line is not None:
            return err
        if src is None:
            return self.locate(err, pos)
        from formac.lang.lexer import line_at, line_col

        line, col = line_col(src, pos)
        return err.located(source, line, col, line_at(src, pos))

    def _step(self) -> None:
        """Count a step (a statement, or a DO pass); past ``max_steps``, stop."""
        self.steps += 1
        if self.max_steps is not None and self.steps > self.max_steps:
            raise self._too_many_steps()

    def _too_many_steps(self) -> FormacEvalError:
        return FormacEvalError(f"the script ran more than {self.max_steps} steps")

    def pli_int(self, expr, what: str) -> int:
        code = expr.code
        if len(code) == 1 and code[0][0] == "num" and type(code[0][2]) is int:
            return code[0][2]  # a literal: nothing to evaluate
        res = self._pli
        res.src, res.source = self.src, self.source
        v = run(expr, res)
        if v.head is NUM and type(v.args[0]) is int:
            return v.args[0]
        raise self._at(FormacEvalError(f"{what} must be an integer, got {v}"), expr.pos)

    def target_sym(self, t: ast.Target) -> Term:
        """The (subscripted) name a target denotes; its subscripts are evaluated."""
        if not t.subscripts:
            return self.name_term(t.name)
        if self.is_callable(t.name):
            raise self._at(FormacEvalError(f"{t.name} is a function, not a variable"), t.pos)
        # (a compiled subscript is called directly, as run() would; one or two
        # subscripts without a list comprehension, a call of its own in 3.11)
        subs = t.subscripts
        e = subs[0]
        vals = [run(e, self) if e.fn is None else e.fn(self)]
        if len(subs) > 1:
            e = subs[1]
            vals.append(run(e, self) if e.fn is None else e.fn(self))
            if len(subs) > 2:
                vals += [run(e, self) if e.fn is None else e.fn(self) for e in subs[2:]]
        try:
            return self.subscripted_name(t.name, vals, array=True)
        except FormacError as e:
            raise self._at(e, t.pos) from None

    def label(self, name: Term) -> str:
        text = self._labels.get(name)
        if text is None:
            text = self._labels[name] = linear(name)
            self._labelled[text] = name
        return text

    # -- SAVE -------------------------------------------------------------------------
    def _save(self, name: Term) -> None:
        if self.frames and name in self.frames[-1]:
            return  # a parameter lives only as long as the call
        if self._sums:
            self._end_sum(name)
        value = self.bindings.pop(name, None)
        if value is None:
            return  # nothing in core: an atom or already saved
        self.values_of.pop(name, None)
        place = self.workfile.append(self._text_of(value) + "\n")
        self._forget_saved(name)
        self.saved[name] = place
        # if the value stays alive anyway (another name or ``outputs`` holds it),
        # reading it back need not parse the file: keep a weak reference
        self._saved_refs[name] = weakref.ref(value)

    def saved_text(self, name: Term) -> str:
        """What the work file holds for the SAVEd ``name`` (its one-line form)."""
        return self.workfile.read(self.saved[name])

    def _text_of(self, value: Term) -> str:
        """``linear(value)``, reusing the text just printed (PRINT_OUT then SAVE)."""
        last = self._last_text
        if last is not None and last[0] is value:
            return last[1]
        return linear(value)

    def _restore(self, name: Term) -> Term:
        from formac.lang.parse import parse

        ref = self._saved_refs.pop(name, None)
        value = ref() if ref is not None else None
        if value is None:  # really dropped from memory: read it back
            value = parse(self.saved_text(name).strip())
        del self.saved[name]
        self.bindings[name] = value
        return value

    def _forget_saved(self, name: Term) -> None:
        # the text stays in the work file (removed as a whole by close())
        self._saved_refs.pop(name, None)
        self.saved.pop(name, None)

    # -- procedures -----------------------------------------------------------------
    def _enter(self, frame: dict) -> None:
        """Push a call's frame: its parameters now stand for the arguments,
        and the caller's parameters for what they stand for outside."""
        values = self.values_of
        for name in (*(self.frames[-1] if self.frames else ()), *frame):
            values.pop(name, None)
        self.frames.append(frame)

    def _leave(self) -> None:
        values = self.values_of
        for name in (*self.frames.pop(), *(self.frames[-1] if self.frames else ())):
            values.pop(name, None)

    def _call(self, proc: tuple, args: list, pos: int) -> Term:
        """Run the F_PROCEDURE ``proc`` on ``args``, called at offset ``pos`` of
        the caller's text; an error inside it also names this call."""
        node, src, source = proc
        if len(args) != len(node.params):
            raise FormacEvalError(f"{node.name} takes {len(node.params)} argument(s), "
                                  f"got {len(args)}")
        if len(self.frames) >= MAX_CALL_DEPTH:
            raise FormacEvalError(f"F_PROCEDURE calls nested more than {MAX_CALL_DEPTH} deep")
        outer = (self.src, self.source)
        frame = {sym(p): a for p, a in zip(node.params, args, strict=True)}
        self._enter(frame)
        self.src, self.source = src, source
        try:
            self.exec_block(node.body)
            raise self._at(FormacEvalError(f"F_PROCEDURE {node.name} ended without F_RETURN"),
                           node.end_pos)
        except _Return as r:
            return r.value
        except FormacError as e:
            if e.line is not None:  # located in the body: say where it was called from
                from formac.lang.lexer import line_at, line_col

                line, col = line_col(outer[0], pos)
                e.calls.append((outer[1], line, col, line_at(outer[0], pos), node.name))
            raise
        finally:
            self._leave()
            self.src, self.source = outer

    # -- statements -----------------------------------------------------------------
    def exec_block(self, body) -> None:
        """Execute statements in order; an error is located at the statement
        (and the LET item) where it happened, if not already.  (One loop for
        the block, not a call per statement: a DO loop runs its body here.)"""
        st = None
        try:
            for st in body:
                self.steps += 1  # (what _step does, without a call)
                if self.max_steps is not None and self.steps > self.max_steps:
                    raise self._too_many_steps()
                if type(st) is ast.Let:  # most statements: no dispatch
                    for item in st.items:
                        try:
                            self.exec_let_item(item)
                        except FormacError as e:
                            raise self._at(e, item.pos) from None
                else:
                    self._exec(st)
        except FormacError as e:
            raise self._at(e, st.pos) from None
        except (_Return, KeyboardInterrupt):
            raise
        except Exception as e:  # a bug: keep where it happened for the command line
            if not hasattr(e, "formac_where"):
                from formac.lang.lexer import line_col

                e.formac_where = (self.source, *line_col(self.src, st.pos))
            raise

    def exec(self, st: ast.Statement) -> None:
        """Execute one statement; errors are located at it if not already."""
        try:
            self.exec_block((st,))
        finally:
            self._settle_sums()

    def _exec(self, st: ast.Statement) -> None:
        match st:  # (a LET is run by exec_block itself; the commonest first)
            case ast.PutSkip():
                n = 1 if st.count is None else self.pli_int(st.count, "the count of PUT SKIP")
                if self.printer == "2d" and n > 1:
                    self.write("\n" * (n - 1))
            case ast.Atomize():
                self._last_text = None  # the printed-text memo must not keep a value alive
                for t in st.targets:
                    name = self.target_sym(t)
                    if self.trace:
                        self._trace_line(t.pos, f"ATOMIZE {self.label(name)}")
                    if self._sums:
                        self._end_sum(name)
                    if self._keep_atomized:
                        self._remember_atomized(name)
                    self.values_of[name] = name
                    if self.frames and name in self.frames[-1]:
                        self.frames[-1][name] = name
                        continue
                    self.bindings.pop(name, None)
                    self._forget_saved(name)
                    self.atomized.add(name)
            case ast.PrintOut():
                for item in st.items:
                    label, value = self.print_item(item)
                    self.print_value(label, value)
            case ast.Do():
                self.exec_do(st)
            case ast.PunchF():
                for item in st.items:
                    label, value = self.print_item(item)
                    if label is None:
                        raise self._at(FormacEvalError("PUNCH_F needs a variable name, such as "
                                                       "PUNCH_F(X(1,1)), not an expression"),
                                       item.pos)
                    if self.trace:
                        self._trace_value(item.pos, label, value, "PUNCH_F ")
                    self.punch(label, value)
            case ast.FReturn():
                raise _Return(run(st.expr, self))
            case ast.Save():
                for t in st.targets:
                    name = self.target_sym(t)
                    if self.trace:
                        self._trace_line(t.pos, f"SAVE {self.label(name)}")
                    self._save(name)
            case ast.MainProcedure():
                self.exec_block(st.body)
            case ast.FFunction():
                self.declared.update(st.names)
                for n in st.names:
                    self.operations.pop(n, None)
                self.subscripted_terms.clear()  # a name declared now is a function from now on
            case ast.ExprStmt():
                self.print_value(None, run(st.expr, self))
            case ast.FProcedure() | ast.FormacOptions() | ast.Null():
                pass
            case ast.ModelList():
                self.exec_model_list(st)
            case ast.PliAssign():
                self.exec_pli_assign(st)
            case ast.Apply():
                self.exec_apply(st)
            case ast.Dynamics():
                self.model.set_dynamics(st.x, st.y, st.spd, self._here(st.pos))
            case ast.Quaternion():
                names = [self.target_sym(t) for t in st.targets]
                self.model.quaternion(names, self._here(st.pos))
            case ast.Time():
                end = None if st.end is None else run(st.end, self)
                self.model.set_time(self.target_sym(st.target), end, self._here(st.pos))
            case _:  # pragma: no cover - the parser builds no other node
                raise AssertionError(st)

    def exec_let_item(self, item: ast.Assign | ast.ChainDecl) -> None:
        if type(item) is ast.ChainDecl:
            name = self.target_sym(item.target)
            variable = None if item.variable is None else run(item.variable, self)
            value = run(item.expr, self)
            self.rules.declare(name, value, variable)
            if self.trace:
                v = "" if variable is None else f",{linear(variable)}"
                self._trace_line(item.pos, f"DIFF({linear(name)}{v}) = "
                                           f"CHAIN({linear(value, self.subscripted)})")
            return
        target = item.target
        name = None if target.subscripts else self._names.get(target.name)  # (name_term's)
        if name is None:
            name = self.target_sym(target)
        frames = self.frames
        sums = item.sums
        if sums is not None and not (self.trace or self.echo or (frames and name in frames[-1])
                                     or (self.procs and not sums.calls.isdisjoint(self.procs))):
            value = self._accumulate(name, sums)
        else:
            f = item.expr.fn  # compiled (what run() would call): the hottest path of a script
            value = f(self) if f is not None else run(item.expr, self)
        # bind the name (here, not in a method of its own: every LET comes here)
        if frames and name in frames[-1]:
            self.values_of[name] = value
            frames[-1][name] = value
        else:
            if value is None:  # its sum grew in place: read, it is built (_lookup)
                self.values_of.pop(name, None)
            else:
                self.values_of[name] = value
                self.bindings[name] = value
                if self._sums:
                    self._sums.pop(name, None)  # (a sum it was growing is dropped)
            if self.atomized:
                self.atomized.discard(name)
            if name in self.saved:  # (_saved_refs holds only saved names)
                self._forget_saved(name)
        if (self.trace or self.echo) and not _imports_a_loop_variable(item):
            # (a loop variable's import shows nothing new: the DO pass is traced)
            if self.trace:
                self._trace_value(item.pos, self.label(name), value)
            elif not frames:
                self.show(self.label(name), value)

    # -- sums that grow in place --------------------------------------------------------
    def _accumulate(self, name: Term, sums: ast.Accumulation) -> Term | None:
        """``LET(V = V + e1 - e2 ...)``: the terms are added to V's sum in
        place (a :class:`~formac.core.canon.SumBuilder`, made from V's value
        the first time), so a loop that adds one term at a time does not
        rebuild the sum each time; the canonical sum is built when V is read
        (:meth:`_lookup`), ATOMIZEd or SAVEd, and at the end of the run.
        Returns None then, or the value to bind when an exact sum could not
        be kept (a float came in: the sum is made as the expression makes it,
        ``add_seq`` of its terms in order)."""
        entry = self._sums.get(name)
        old = self.values_of[name] if entry is None else None  # (V is read first)
        items = []
        for e, sign in sums.terms:
            items.append((e.fn(self) if e.fn is not None else run(e, self), sign))
        if entry is None:
            builder = SumBuilder()
            if builder.add_exact(((old, 1), *items)):
                self._sums[name] = [builder, None]
                self.bindings[name] = old  # (its place: the sum is bound there when built)
                return None
        elif entry[0].add_exact(items):
            entry[1] = None
            return None
        else:
            old = self._sum_value(name)
            del self._sums[name]
        terms = [x if sign == 1 else neg(x) for x, sign in items]
        terms.insert(sums.index, old)
        return add_seq(terms)

    def _sum_value(self, name: Term) -> Term:
        """The canonical sum that ``name`` has grown to (bound, from now on,
        until more is added)."""
        entry = self._sums[name]
        value = entry[1]
        if value is None:
            value = entry[1] = entry[0].term()
            self.bindings[name] = value
        return value

    def _end_sum(self, name: Term) -> None:
        """Bind the sum ``name`` has grown to, and grow it no more in place."""
        if name in self._sums:
            self._sum_value(name)
            del self._sums[name]
            self.values_of.pop(name, None)

    def _settle_sums(self) -> None:
        """Bind every sum grown in place (the end of a run or a statement run
        from outside: ``bindings`` is then what the script assigned)."""
        for name in list(self._sums):
            self._end_sum(name)

    # -- model statements, plain assignments, effects -------------------------------------
    def _here(self, pos: int) -> tuple:
        """Where ``pos`` of the code running now is, for the model's errors."""
        return (self.src, self.source, pos)

    def exec_model_list(self, st: ast.ModelList) -> None:
        """COORDINATE, SPEED, DEFINE, OUTPUT, ... : each item is evaluated now
        (its subscripts and its value, as LET would) and recorded."""
        record = MODEL_ITEMS[st.word]
        self.model.statement(st.word, self._here(st.pos))
        for item in st.items:
            try:
                name = self.target_sym(item.target)
                value = None if item.expr is None else run(item.expr, self)
                if st.word == "PARAMETER" and self.label(name) in self.outside:
                    self._fix_parameter(name, item)
                else:
                    record(self.model, name, value, self._here(item.pos))
            except FormacError as e:
                raise self._at(e, item.pos) from None

    def _fix_parameter(self, name: Term, item: ast.ModelItem) -> None:
        """PARAMETER of a name with an outside value: LET(NAME = value), and a
        constant of the model."""
        v = self.outside[self.label(name)]
        self.exec_let_item(ast.Assign(item.target, Expr((("num", item.pos, v),), item.pos),
                                      item.pos))
        self.model.fix(name, num(v), self._here(item.pos))

    def exec_pli_assign(self, st: ast.PliAssign) -> None:
        """``N = 4;``: the PL/I variable N; a value from outside wins."""
        name = st.name
        if name in self.outside:
            v = self.outside[name]
            if type(v) is not int:
                raise FormacEvalError(f"{name} = ...: the value of {name} set from outside must "
                                      f"be an integer, got {v!r}")
            self.pli[name] = v
            return
        self.pli[name] = self.pli_int(st.expr, f"the value of {name} in the assignment "
                                                f"{name} = ...")

    def exec_apply(self, st: ast.Apply) -> None:
        """``APPLY(P);``: the part P of every effect file, in order, here."""
        self.applied.add(st.name)
        outer = (self.src, self.source)
        for program, parts in self.effects:
            part = parts.get(st.name)
            if part is None:
                continue
            self.src, self.source = program.src, program.source
            try:
                self.exec_block(part.body)
            finally:
                self.src, self.source = outer

    def _remember_atomized(self, name: Term) -> None:
        """Keep the value ``name`` has as it is ATOMIZEd (the model may need it)."""
        if self.frames and name in self.frames[-1]:
            return
        value = self.bindings.get(name)
        if value is None and name in self.saved:
            value = self._restore(name)
        if value is not None:
            self.atomized_values[name] = value

    # -- the trace ----------------------------------------------------------------
    def _trace_line(self, pos: int, text: str) -> None:
        """A trace line, ``FILE:LINE: text``, wrapped to the width after an
        operator or a blank (LaTeX comments with the LaTeX printer)."""
        from formac.lang.lexer import line_col

        mark = "% " if self.printer == "latex" else ""
        line, _ = line_col(self.src, pos)
        where = f"{os.path.basename(self.source or '<input>')}:{line}"  # (short: for reading)
        lines = _wrap(f"{where}: {text}", self.width - len(mark))
        self.write("".join(f"{mark}{line}\n" for line in lines))

    def _trace_value(self, pos: int, label: str, value: Term, word: str = "") -> None:
        """The statement at ``pos`` (after ``word``), then ``label = value`` as
        PRINT_OUT shows it."""
        self._trace_line(pos, word + self._statement_text(pos))
        self.show(label, value)

    def _statement_text(self, pos: int) -> str:
        """The text of the statement (or LET item) that starts at offset
        ``pos``: its tokens up to the ``;`` or the unmatched ``)`` that ends it,
        one blank where the script has blanks, line breaks or comments."""
        key = (self.src, pos)
        text = self._texts.get(key)
        if text is not None:
            return text
        if self._tokens[0] is not self.src:
            from formac.lang.lexer import tokenize

            ts = tokenize(self.src)
            self._tokens = (self.src, ts, [tok.pos for tok in ts])
        _, ts, starts = self._tokens
        pieces: list[str] = []
        depth = 0
        end = None
        for tok in ts[bisect.bisect_left(starts, pos):]:
            if tok.kind == "END" or (tok.kind == "OP" and (
                    (tok.text == ";" and depth == 0) or (tok.text == ")" and depth == 0))):
                break
            if tok.kind == "OP":
                depth += (tok.text == "(") - (tok.text == ")")
            raw = f'"{tok.text}"' if tok.kind == "STR" else tok.text
            pieces.append(" " + raw if end is not None and tok.pos > end else raw)
            end = tok.pos + len(raw)
        text = self._texts[key] = "".join(pieces)
        return text

    def exec_do(self, st: ast.Do) -> None:
        start = self.pli_int(st.start, f"the start of DO {st.var}")
        stop = self.pli_int(st.stop, f"the end (TO) of DO {st.var}")
        step = 1 if st.step is None else self.pli_int(st.step, f"the step (BY) of DO {st.var}")
        if step == 0:
            raise self._at(FormacEvalError(f"DO {st.var}: BY 0 would loop forever"), st.step.pos)
        pli, var, body, run_block = self.pli, st.var, st.body, self.exec_block
        v = start
        while (v <= stop) if step > 0 else (v >= stop):
            pli[var] = v
            self._step()
            if self.trace:
                self._trace_line(st.pos, f"DO {var} = {v}")
            run_block(body)
            v = pli[var] + step
        pli[var] = v

    # -- output ---------------------------------------------------------------------
    def print_item(self, item: ast.PrintItem) -> tuple[str | None, Term]:
        t = item.target
        if t is not None and not (t.subscripts and self.is_callable(t.name)):
            name = self.target_sym(t)
            return self.label(name), self.lookup(name)
        return None, run(item.expr, self)

    def print_value(self, label: str | None, value: Term) -> None:
        """PRINT_OUT: show ``label = value`` and record it in ``outputs``."""
        if self.keep_outputs:
            self.outputs.append((label, value))
            self.printed.append((label, value))
        self.show(label, value)

    def show(self, label: str | None, value: Term) -> None:
        """Write ``label = value`` in the chosen print style."""
        null = label is not None and value in self.atomized and self.label(value) == label
        if self.printer == "linear":
            if null:
                self.write(f"{label} =\n")
            else:
                text = linear(value)
                self._last_text = (value, text)
                self.write(text + "\n" if label is None else f"{label} = {text}\n")
            return
        if self.printer == "latex":
            from formac.printing.latex import block

            name = None if label is None else self._labelled[label]
            self.write(block(name, None if null else value, width=self.width))
            return
        from formac.printing.twod import render

        lines = render(label, None if null else value, width=self.width,
                       subscripted=self.subscripted)
        self.write("".join(line + "\n" for line in lines))

    def punch(self, label: str, value: Term) -> None:
        if self.keep_outputs:
            self.outputs.append((label, value))
        self.punched.append((label, value))
        self._cards = None
        if self.show_cards:
            make_cards = _statement_cards()
            if make_cards is not None:
                self.write("".join(card + "\n" for card in make_cards(label, value)))

    @property
    def cards(self) -> list[str]:
        """The FORTRAN cards of every PUNCH_F so far (made on first use)."""
        if self._cards is None:
            make_cards = _statement_cards()
            self._cards = [] if make_cards is None else [
                card for label, value in self.punched for card in make_cards(label, value)]
        return self._cards


def _wrap(text: str, width: int, indent: str = "    ") -> list[str]:
    """``text`` in lines of at most ``width`` characters, the later ones
    indented, each broken after a blank, an operator or a comma (anywhere,
    if a piece has none)."""
    width = max(width, 2 * len(indent) + 8)  # (room for more than the indent)
    lines = []
    while len(text) > width:
        cut = max((k + 1 for k in range(width // 2, width) if text[k] in " +-*/=,;"),
                  default=width)
        lines.append(text[:cut].rstrip())
        text = indent + text[cut:].lstrip()
    lines.append(text)
    return lines


def _imports_a_loop_variable(item: ast.Assign) -> bool:
    """True for ``LET(J="J")``: the item's value is a string, a PL/I variable."""
    code = item.expr.code
    return len(code) == 1 and code[0][0] == "str"


def _statement_cards():
    """``formac.printing.fortran.statement_cards`` if that printer exists."""
    try:
        from formac.printing.fortran import statement_cards
    except ImportError as e:
        if getattr(e, "name", None) in (None, "formac.printing.fortran"):
            return None
        raise
    return statement_cards


#: model statement word -> the ModelBuilder method that records one item
MODEL_ITEMS = {
    "COORDINATE": ModelBuilder.coordinate, "SPEED": ModelBuilder.speed,
    "DEFINE": ModelBuilder.define, "OUTPUT": ModelBuilder.output,
    "INTEGRAL": ModelBuilder.integral, "PARAMETER": ModelBuilder.parameter,
    "INITIAL": ModelBuilder.initial_value, "CONSERVED": ModelBuilder.conserve,
    "LOCK": ModelBuilder.lock,
}


def _outside_values(constants) -> dict:
    """``constants`` checked: names (str) to finite numbers."""
    out = {}
    for k, v in (constants or {}).items():
        if not isinstance(k, str) or not k:
            raise TypeError(f"`constants`: a name must be a non-empty string, not {k!r}")
        if type(v) not in (int, float, Fraction) or (type(v) is float and not math.isfinite(v)):
            raise ValueError(f"`constants`: the value of {k} must be a finite number, "
                             f"got {v!r}")
        out[k] = v
    return out


def run_script(text: str, source: str | None = None, **options) -> Interpreter:
    """Parse and run a whole script, and end the run (:meth:`Interpreter.finish`:
    effect parts applied, outside constants used, the model resolved); return
    the interpreter (its work folder already removed).  ``options`` go to
    :class:`Interpreter` (``constants=``, ``effects=[(source, text), ...]``, ...).

    >>> it = run_script("N = 3; DO J = 1 TO N; PUT SKIP; END;", constants={"N": 2})
    >>> it.pli["N"], it.model_spec() is None
    (2, True)
    """
    it = Interpreter(**options)
    try:
        it.run_text(text, source)
        it.finish()
    finally:
        it.close()
    return it

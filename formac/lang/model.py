"""What a script is a model of: the record of its model statements, and the
:class:`ModelSpec` resolved at the end of the run.

The model statements (see ``docs/model.md``) record into a
:class:`ModelBuilder` as they run; nothing is bound by them.  At the end of
the run :meth:`ModelBuilder.spec` resolves the record:

* a name referenced by DYNAMICS (the entries ``X(i,k)``, ``Y(i)``) or by an
  OUTPUT item without ``=`` takes the value it has at the end of the run, or,
  if it was ATOMIZEd, the value it had then;
* an atom inside a model expression that is an ATOMIZEd name with a value is
  resolved the same way, transitively, and becomes an *intermediate*: an
  assignment computed once, before what uses it (``Y(1)`` of a script may
  hold the atom ``X(1,6)``).  A declared name (coordinate, speed, parameter,
  definition, integral, output, time) is never resolved: it stays itself;
* every atom left must be declared: anything else is an error naming the
  atom and where it is used (``X(1,1) uses MX, which is no coordinate,
  speed, parameter or definition``), located at the statement that asked
  for the value.

Labels are the one-line texts of the names (``"H(1)"``).  The state is the
coordinates, then the speeds, then the integrals, in declared order; the
parameter vector is the parameters in declared order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import PurePath

from formac.core.canon import ZERO, add_seq, mul, sym
from formac.core.graph import leaves
from formac.core.term import NUM, SYM, Term
from formac.errors import FormacError, FormacEvalError
from formac.lang.lexer import line_at, line_col
from formac.ops.expand import expand
from formac.ops.replace import replace_all
from formac.printing.linear import linear

__all__ = ["DEFAULT_T_END", "ModelBuilder", "ModelSpec", "label"]

DEFAULT_T_END = 10.0  # the standard end time of a simulation when no TIME gives one

# (script text, its name, offset): where a statement or item is, for errors
Where = tuple


def label(t: Term) -> str:
    """The label of a name: its one-line text, ``"H(1)"``."""
    return linear(t)


def _number(v):
    """A number of the model as JSON has it (a float)."""
    return float(v)


@dataclass(frozen=True)
class ModelSpec:
    """The model a script declares, resolved: Terms, not text.

    ``coordinates`` are ``(name, rate)`` pairs, ``defines``,
    ``intermediates``, ``outputs`` and ``integrals`` ``(name, value)`` pairs,
    ``x`` maps ``(i, k)`` and ``y`` maps ``i`` (1-based speed positions) to
    terms, ``parameters`` are ``(name, standard value)`` pairs, ``initial``
    maps coordinates and speeds to their standard initial values (the others
    start at 0).  ``computed`` holds the definitions, intermediates and
    outputs in an order in which each comes after what it uses.
    """

    name: str
    coordinates: tuple
    speeds: tuple
    locked: tuple
    defines: tuple
    intermediates: tuple
    x: dict
    y: dict
    spd: bool
    outputs: tuple
    integrals: tuple
    parameters: tuple
    initial: dict
    quaternions: tuple
    conserved: tuple
    time: Term | None
    t_end: float | None
    constants: dict
    source: str | None = None
    effects: tuple = ()
    arrays: tuple = ("X", "Y")  # the script's names of X and Y
    computed: tuple = field(default=(), compare=False)

    @property
    def state(self) -> tuple:
        """The state's names in order: coordinates, speeds, integrals."""
        return (*(q for q, _ in self.coordinates), *self.speeds, *(w for w, _ in self.integrals))

    def metadata(self) -> dict:
        """The JSON-able description of the model (``model.json``, less what
        only the derivation knows: its time)."""
        return {
            "name": self.name,
            "source": self.source,
            "coordinates": [label(q) for q, _ in self.coordinates],
            "speeds": [label(u) for u in self.speeds],
            "integrals": [label(w) for w, _ in self.integrals],
            "parameters": [[label(p), _number(v)] for p, v in self.parameters],
            "initial": {label(k): _number(v) for k, v in self.initial.items()},
            "outputs": [label(o) for o, _ in self.outputs],
            "conserved": [label(c) for c in self.conserved],
            "quaternions": [[label(e) for e in q] for q in self.quaternions],
            "locked": [label(u) for u in self.locked],
            "spd": self.spd,
            "time": None if self.time is None else label(self.time),
            "t_end": DEFAULT_T_END if self.t_end is None else self.t_end,
            "constants": dict(self.constants),
            "effects": list(self.effects),
        }


def _error(where: Where, msg: str) -> FormacError:
    src, source, pos = where
    line, col = line_col(src, pos)
    return FormacEvalError(msg, source=source, line=line, column=col, text=line_at(src, pos))


def _place(where: Where) -> str:
    src, source, pos = where
    return f"{source or '<input>'}:{line_col(src, pos)[0]}"


# how messages name each kind of declaration
KINDS = {"coordinate": "a coordinate", "speed": "a speed", "parameter": "a parameter",
         "define": "a definition", "integral": "an integral", "output": "an output",
         "time": "the time", "constant": "a constant from outside"}


class ModelBuilder:
    """The model statements of a run, as they ran (the interpreter's model
    description).  Each method records one item; ``where`` is ``(script text,
    its name, offset)`` of the item, for errors at the end of the run."""

    def __init__(self) -> None:
        self.kinds: dict[Term, tuple[str, Where]] = {}
        self.coordinates: list = []  # (name, rate, where)
        self.speeds: list = []  # (name, where)
        self.dynamics: tuple | None = None  # (x, y, spd, where)
        self.defines: list = []  # (name, value, where)
        self.outputs: list = []  # (name, value or None, where)
        self.integrals: list = []  # (name, value, where)
        self.parameters: list = []  # (name, number, where)
        self.fixed: dict[Term, Term] = {}  # parameters given a value from outside
        self.initial: dict[Term, tuple] = {}  # name -> (number, where)
        self.main: str | None = None  # the script's name (its values yield to effects')
        self.quaternions: list = []  # (names, where)
        # per file (its name): the items (name, where, defined) of its last CONSERVED
        self.conserved: dict[str | None, list] = {}
        self.locked: list = []  # (name, where)
        self.time: tuple | None = None  # (name, end or None, where)

    def _declare(self, name: Term, kind: str, where: Where) -> None:
        old = self.kinds.get(name)
        if old is not None:
            raise FormacEvalError(f"{label(name)} is already {KINDS[old[0]]} "
                                  f"(declared at {_place(old[1])})")
        self.kinds[name] = (kind, where)

    # -- the statements, item by item ------------------------------------------------
    def statement(self, word: str, where: Where) -> None:
        """A list statement ``word`` starts at ``where`` (a CONSERVED replaces
        the list of its file)."""
        if word == "CONSERVED":
            self.conserved[where[1]] = []

    def coordinate(self, name: Term, rate: Term, where: Where) -> None:
        self._declare(name, "coordinate", where)
        self.coordinates.append((name, rate, where))

    def speed(self, name: Term, value, where: Where) -> None:
        self._declare(name, "speed", where)
        self.speeds.append((name, where))

    def define(self, name: Term, value: Term, where: Where) -> None:
        self._declare(name, "define", where)
        self.defines.append((name, value, where))

    def output(self, name: Term, value: Term | None, where: Where) -> None:
        self._declare(name, "output", where)
        self.outputs.append((name, value, where))

    def integral(self, name: Term, value: Term, where: Where) -> None:
        self._declare(name, "integral", where)
        self.integrals.append((name, value, where))

    def parameter(self, name: Term, value: Term, where: Where) -> None:
        v = _a_number(value, f"PARAMETER({label(name)} = ...)")
        self._declare(name, "parameter", where)
        self.parameters.append((name, v, where))

    def fix(self, name: Term, value: Term, where: Where) -> None:
        """A PARAMETER whose name has a value from outside: a constant."""
        self._declare(name, "constant", where)
        self.fixed[name] = value

    def initial_value(self, name: Term, value: Term, where: Where) -> None:
        """An item of INITIAL: an effect file's value replaces the script's
        (:attr:`main` names the script), twice in one file is an error."""
        v = _a_number(value, f"INITIAL({label(name)} = ...)")
        old = self.initial.get(name)
        if old is not None and old[1][1] == where[1]:
            raise FormacEvalError(f"INITIAL({label(name)} = ...) is given twice (first at "
                                  f"{_place(old[1])})")
        if old is None or where[1] != self.main:
            self.initial[name] = (v, where)

    def conserve(self, name: Term, value: Term | None, where: Where) -> None:
        """An item of CONSERVED (``NAME = expr`` also defines the output)."""
        if value is not None:
            self.output(name, value, where)
        self.conserved.setdefault(where[1], []).append((name, where, value is not None))

    def conserved_outputs(self, main: str | None) -> list:
        """The model's conserved outputs ``(name, where)``: the main script's
        list and the quantities the effect files define in theirs
        (``CONSERVED(KV = ...)``), less what an effect file that states a
        CONSERVED of its own leaves out of its list (the names it keeps and
        the quantities it defines): a damper that keeps ``HABS`` leaves the
        script's ``KE`` out, and a spring's ``KV`` with it."""
        effects = [items for source, items in self.conserved.items() if source != main]
        out = [*self.conserved.get(main, ()), *(i for items in effects for i in items if i[2])]
        for items in effects:
            names = {name for name, _, _ in items}
            out = [i for i in out if i[0] in names]
        return list({name: (name, where) for name, where, _ in out}.values())

    def lock(self, name: Term, value, where: Where) -> None:
        self.locked.append((name, where))

    def set_dynamics(self, x: str, y: str, spd: bool, where: Where) -> None:
        if self.dynamics is not None:
            raise FormacEvalError(f"DYNAMICS is given twice (first at "
                                  f"{_place(self.dynamics[3])})")
        self.dynamics = (x, y, spd, where)

    def quaternion(self, names: list, where: Where) -> None:
        if len(set(names)) != 4:
            raise FormacEvalError("QUATERNION needs four different coordinates")
        self.quaternions.append((tuple(names), where))

    def set_time(self, name: Term, end: Term | None, where: Where) -> None:
        if self.time is not None:
            raise FormacEvalError(f"TIME is given twice (first at {_place(self.time[2])})")
        t_end = None
        if end is not None:
            t_end = float(_a_number(end, "the end time in TIME(T, end)"))
            if not t_end > 0:
                raise FormacEvalError(f"the end time in TIME(T, end) must be positive, got {end}")
        self._declare(name, "time", where)
        self.time = (name, t_end, where)

    # -- the end of the run ----------------------------------------------------------
    def spec(self, final, atomized, *, source: str | None = None, effects=(),
             constants=None) -> ModelSpec | None:
        """The resolved model, or None if the script declares none.

        ``final(name)`` is the value of ``name`` at the end of the run (or
        when it was ATOMIZEd), None for an atom; ``atomized`` holds the names
        ATOMIZEd with a value.
        """
        if self.dynamics is None:
            return None
        xname, yname, spd, dyn_where = self.dynamics
        n = len(self.speeds)
        if n == 0:
            raise _error(dyn_where, f"DYNAMICS({xname}, {yname}) needs the generalized speeds: "
                                    "declare them with SPEED(...)")
        self._check_references()
        x = {(i, k): self._value_of(sym(xname, (i, k)), dyn_where, f"DYNAMICS({xname}, "
                                    f"{yname}) needs {xname}(i,k) for i, k = 1..{n}", final)
             for i in range(1, n + 1) for k in range(1, n + 1)}
        y = {i: self._value_of(sym(yname, (i,)), dyn_where, f"DYNAMICS({xname}, {yname}) "
                               f"needs {yname}(i) for i = 1..{n}", final)
             for i in range(1, n + 1)}
        outputs = [(o, v if v is not None else self._value_of(
            o, w, f"OUTPUT({label(o)}) names it", final), w) for o, v, w in self.outputs]
        roots = [(label(d), v, w) for d, v, w in self.defines]
        roots += [(f"{xname}({i},{k})", v, dyn_where) for (i, k), v in x.items()]
        roots += [(f"{yname}({i})", v, dyn_where) for i, v in y.items()]
        roots += [(f"the rate of {label(q)}", r, w) for q, r, w in self.coordinates]
        roots += [(f"the integrand of {label(q)}", v, w) for q, v, w in self.integrals]
        roots += [(label(o), v, w) for o, v, w in outputs]
        intermediates, fold = _numbers_put_in(self._resolve(roots, final, atomized),
                                               self.fixed)
        x = {k: fold(v) for k, v in x.items()}
        y = {k: fold(v) for k, v in y.items()}
        outputs = [(o, fold(v), w) for o, v, w in outputs]
        defines = [(d, fold(v), w) for d, v, w in self.defines]
        rates = [(q, fold(r)) for q, r, _ in self.coordinates]
        integrals = [(q, fold(v)) for q, v, _ in self.integrals]
        computed = _order([*defines, *intermediates, *outputs])
        self._check_quaternions()
        return ModelSpec(
            name=_model_name(source),
            coordinates=tuple(rates),
            speeds=tuple(u for u, _ in self.speeds),
            locked=tuple(u for u, _ in self.locked),
            defines=tuple((d, v) for d, v, _ in defines),
            intermediates=tuple((m, v) for m, v, _ in intermediates),
            x=x, y=y, spd=spd,
            outputs=tuple((o, v) for o, v, _ in outputs),
            integrals=tuple(integrals),
            parameters=tuple((p, v) for p, v, _ in self.parameters),
            initial={k: v for k, (v, _) in self.initial.items()},
            quaternions=tuple(q for q, _ in self.quaternions),
            conserved=tuple(c for c, _ in self.conserved_outputs(source)),
            time=None if self.time is None else self.time[0],
            t_end=None if self.time is None else self.time[1],
            constants=dict(constants or {}),
            source=source, effects=tuple(effects), arrays=(xname, yname),
            computed=tuple((m, v) for m, v, _ in computed),
        )

    @staticmethod
    def _value_of(name: Term, where: Where, why: str, final) -> Term:
        v = final(name)
        if v is None:
            raise _error(where, f"{label(name)} has no value at the end of the run ({why})")
        return v

    def _kind(self, name: Term) -> str | None:
        k = self.kinds.get(name)
        return None if k is None else k[0]

    def _check_references(self) -> None:
        """INITIAL, LOCK, QUATERNION and CONSERVED name what they must."""
        for name, (_, where) in self.initial.items():
            if self._kind(name) not in ("coordinate", "speed"):
                raise _error(where, f"INITIAL({label(name)} = ...): {label(name)} is no "
                                    "coordinate or speed")
        locked = set()
        for name, where in self.locked:
            if self._kind(name) != "speed":
                raise _error(where, f"LOCK({label(name)}): {label(name)} is no speed")
            if name in locked:
                raise _error(where, f"LOCK({label(name)}) is given twice")
            locked.add(name)
            v = self.initial.get(name, (0, None))[0]
            if v != 0:
                raise _error(where, f"LOCK({label(name)}): the locked speed must start at 0, "
                                    f"but INITIAL gives {v}")
        members: set = set()
        for names, where in self.quaternions:
            for e in names:
                if self._kind(e) != "coordinate":
                    raise _error(where, f"QUATERNION: {label(e)} is no coordinate")
                if e in members:
                    raise _error(where, f"QUATERNION: {label(e)} is in two quaternions")
                members.add(e)
        for name, where, _ in (i for items in self.conserved.values() for i in items):
            if self._kind(name) != "output":
                raise _error(where, f"CONSERVED({label(name)}): {label(name)} is no OUTPUT "
                                    f"(declare it with OUTPUT, or write CONSERVED({label(name)}"
                                    " = expr))")

    def _resolve(self, roots: list, final, atomized) -> list:
        """The intermediates the roots need, in dependency order: ``(name,
        value, where)``; an undeclared atom is an error located at the
        statement of the root that uses it."""
        out: list = []
        done: dict[Term, bool] = {}  # False: being resolved, True: resolved
        entry: dict = {}  # name being resolved -> its (name, value, where)
        seen: set = set()  # nodes of the roots already checked
        for user, value, where in roots:
            # an explicit stack of (who uses the leaves, the leaves left, the
            # ATOMIZEd name they belong to)
            stack = [(user, iter(leaves(value, seen)), None)]
            while stack:
                user, pending, owner = stack[-1]
                leaf = next(pending, None)
                if leaf is None:
                    stack.pop()
                    if owner is not None:
                        done[owner] = True
                        out.append(entry.pop(owner))
                    continue
                kind = self._kind(leaf)
                if kind is not None and kind != "constant":
                    continue  # declared: it stays itself
                if leaf in done:
                    if not done[leaf]:
                        raise _error(where, f"{label(leaf)} is defined in terms of itself "
                                            f"(through {user})")
                    continue
                if kind == "constant":
                    done[leaf] = True
                    out.append((leaf, self.fixed[leaf], where))
                elif leaf.head is SYM and leaf in atomized:
                    v = final(leaf)
                    done[leaf] = False
                    entry[leaf] = (leaf, v, where)
                    stack.append((label(leaf), iter(leaves(v)), leaf))
                else:
                    raise _error(where, f"{user} uses {label(leaf)}, which is no coordinate, "
                                        "speed, parameter or definition")
        return out

    def _check_quaternions(self) -> None:
        """The rates of a quaternion keep its norm: sum of E(i)*RATE(E(i)) is 0."""
        rates = {q: r for q, r, _ in self.coordinates}
        for names, where in self.quaternions:
            if expand(add_seq([mul(e, rates[e]) for e in names])) is not ZERO:
                raise _error(where, "QUATERNION: the rates of " + ", ".join(map(label, names))
                             + " do not keep the norm (E(1)*RATE(E(1))+... must expand to 0, "
                               "as eps' = 1/2 eps (x) (w, 0) does)")



def _a_number(value: Term, what: str):
    if value.head is not NUM:
        raise FormacEvalError(f"{what}: the value must be a number, got {value}")
    v = value.args[0]
    return v.numerator if type(v) is Fraction and v.denominator == 1 else v


def _numbers_put_in(intermediates: list, fixed) -> tuple[list, object]:
    """The intermediates (in dependency order) less those whose value is an
    exact number (but for the constants ``fixed`` from outside, which keep
    their names), and ``fold(value)``, the value with those numbers put in
    for their names: a name for 0 (a rate free of every speed, say) computes
    nothing, and what uses it simplifies (``T2+WT`` is ``T2`` when ``WT`` is
    0).  A value that becomes a number that way is put in too; a float is
    kept as a name, since putting it in could change how a float sum rounds."""
    numbers: dict = {}
    kept = []

    def fold(v: Term) -> Term:
        return replace_all(v, *(x for pair in numbers.items() for x in pair)) if numbers else v

    for name, value, where in intermediates:
        value = fold(value)
        if value.head is NUM and type(value.args[0]) is not float and name not in fixed:
            numbers[name] = value
        else:
            kept.append((name, value, where))
    return kept, fold


def _order(entries: list) -> list:
    """``(name, value, where)`` entries in an order in which each comes after
    the entries whose names its value uses (in the given order otherwise)."""
    by_name = {name: (name, value, where) for name, value, where in entries}
    out: list = []
    done: dict = {}  # False: its uses being ordered, True: placed
    for root, _, _ in entries:
        if root in done:
            continue
        done[root] = False
        stack = [(root, iter([x for x in leaves(by_name[root][1]) if x in by_name]))]
        while stack:
            name, pending = stack[-1]
            d = next(pending, None)
            if d is None:
                stack.pop()
                done[name] = True
                out.append(by_name[name])
            elif d not in done:
                done[d] = False
                stack.append((d, iter([x for x in leaves(by_name[d][1]) if x in by_name])))
            elif not done[d]:
                raise _error(by_name[d][2], f"{label(d)} is defined in terms of itself "
                                            f"(through {label(name)})")
    return out


def _model_name(source: str | None) -> str:
    if not source or source.startswith("<"):
        return "model"
    return PurePath(source).stem

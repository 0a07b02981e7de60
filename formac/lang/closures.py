"""Expressions compiled to nested Python closures: the fast way to run them.

:func:`compile_expr` turns the postfix code of an
:class:`~formac.lang.expr.Expr` into one function ``f(resolver) -> Term``
made of small closures, one per operation, so running an expression in a DO
loop costs a few Python calls instead of a pass of the stack machine of
:func:`formac.lang.evaluate.run`.  The two give the same values and the same
error positions: sums and products are collected n-ary (``A+B-C`` is one
``add_seq``), operands are evaluated left to right, and an error is located
at the operation that raised it.

Closures nest as deep as the expression does, so an expression deeper than
:data:`MAX_DEPTH` is not compiled (``compile_expr`` returns None) and runs on
the stack machine, which never recurses.
"""

from __future__ import annotations

from formac.core import canon
from formac.core.canon import num, sym
from formac.core.term import term_cache
from formac.errors import FormacError
from formac.lang.names import CALLABLE_NAMES

__all__ = ["MAX_DEPTH", "compile_expr"]

# F_PROCEDURE calls nest expressions inside expressions: keep the closures
# shallow so that even 20 nested calls stay far from Python's recursion limit
MAX_DEPTH = 24


class _Chain:
    """Operands of a run of ``+``/``-`` (or of ``*``) still being collected."""

    __slots__ = ("depth", "fs", "op")

    def __init__(self, op: str, fs: list, depth: int) -> None:
        self.op = op
        self.fs = fs
        self.depth = depth


def _located(f, pos: int):
    def g(res):
        try:
            return f(res)
        except FormacError as e:
            raise res.locate(e, pos) from None

    return g


def _const(t):
    return lambda res: t


_atoms = term_cache()  # name -> its atom (a script names the same few names often;
# emptied by every sweep, like the caches keyed by terms)


def _name(name: str, pos: int):
    t = _atoms.get(name)  # the atom, made once: the resolver says what it stands for
    if t is None:
        t = _atoms[name] = sym(name)

    def f(res):
        try:
            return res.values_of[t]  # (res.lookup(t), without a call when it is known)
        except FormacError as e:
            raise res.locate(e, pos) from None

    return f


def _neg(g, pos: int):
    def f(res):
        v = g(res)
        try:
            return canon.neg(v)
        except FormacError as e:
            raise res.locate(e, pos) from None

    return f


def _binary(op, a, b, pos: int):
    def f(res):
        x = a(res)
        y = b(res)
        try:
            return op(x, y)
        except FormacError as e:
            raise res.locate(e, pos) from None

    return f


def _gather(fs: list):
    """``res -> [f(res) for f in fs]``, left to right; unrolled for up to four
    operands (a list comprehension is a call of its own in Python 3.11)."""
    n = len(fs)
    if n == 1:
        (f0,) = fs
        return lambda res: [f0(res)]
    if n == 2:
        f0, f1 = fs
        return lambda res: [f0(res), f1(res)]
    if n == 3:
        f0, f1, f2 = fs
        return lambda res: [f0(res), f1(res), f2(res)]
    if n == 4:
        f0, f1, f2, f3 = fs
        return lambda res: [f0(res), f1(res), f2(res), f3(res)]
    return lambda res: [h(res) for h in fs]


def _collect(seq, fs: list, pos: int):
    """``seq([f(res) for f in fs])``: add_seq or mul_seq over the operands."""
    if len(fs) == 2:
        f0, f1 = fs

        def f(res):
            x = f0(res)
            y = f1(res)
            try:
                return seq((x, y))
            except FormacError as e:
                raise res.locate(e, pos) from None

        return f

    gather = _gather(fs)

    def g(res):
        xs = gather(res)
        try:
            return seq(xs)
        except FormacError as e:
            raise res.locate(e, pos) from None

    return g


def _ref(name, sizes, literal, group_fs, impl_fs, pos: int):
    if impl_fs is None and len(group_fs) == 1 and name not in CALLABLE_NAMES:
        return _subscripted_ref(name, sizes, literal, group_fs[0], pos)
    if impl_fs is None and len(group_fs) == 1:
        (grp,) = group_fs
        if len(grp) == 1:  # NAME(a): the commonest reference, unrolled
            (h0,) = grp

            def one1(res):
                args = [h0(res)]
                try:
                    op = res.operations.get(name)  # EXPAND(E): run directly
                    if op is not None:
                        return op(res, name, args)
                    return res.ref1(name, sizes, literal, args, pos)
                except FormacError as e:
                    raise res.locate(e, pos) from None

            return one1
        gather = _gather(grp)

        def one(res):
            args = gather(res)
            try:
                op = res.operations.get(name)  # REPLACE(E, A, B): run directly
                if op is not None:
                    return op(res, name, args)
                return res.ref1(name, sizes, literal, args, pos)
            except FormacError as e:
                raise res.locate(e, pos) from None

        return one

    if impl_fs is not None and len(impl_fs) == 1 and (
            not group_fs or (len(group_fs) == 1 and len(group_fs[0]) == 1)):
        # Q.(T) or U(J).(T): an implicit function of one argument, unrolled
        (i0,) = impl_fs
        h0 = group_fs[0][0] if group_fs else None

        if h0 is None:
            def impl0(res):
                arg = i0(res)
                t = res.implicit_terms.get((name, sizes, literal, None, arg))  # (ref's key)
                if t is not None:
                    return t
                try:
                    return res.impl1(name, sizes, literal, [], arg, pos)
                except FormacError as e:
                    raise res.locate(e, pos) from None

            return impl0

        def impl1(res):
            a = h0(res)
            arg = i0(res)
            t = res.implicit_terms.get((name, sizes, literal, a, None, arg))  # (ref's key)
            if t is not None:
                return t
            try:
                return res.impl1(name, sizes, literal, [a], arg, pos)
            except FormacError as e:
                raise res.locate(e, pos) from None

        return impl1

    def f(res):
        groups = [[h(res) for h in grp] for grp in group_fs]
        iargs = None if impl_fs is None else [h(res) for h in impl_fs]
        try:
            return res.ref(name, sizes, literal, groups, iargs, pos)
        except FormacError as e:
            raise res.locate(e, pos) from None

    return f


def _subscripted_ref(name, sizes, literal, grp, pos: int):
    """``NAME(a, ...)`` for a name that is no built-in function: most often a
    subscripted name met before, found in the resolver's ``subscripted_terms``
    by its subscripts (no call); otherwise the resolver's ``ref1`` decides."""
    if len(grp) == 1:  # NAME(a): the commonest reference, unrolled
        (h0,) = grp

        def sub1(res):
            a = h0(res)
            try:
                t = res.subscripted_terms.get((name, a))
                if t is not None:
                    return res.values_of[t]
                return res.ref1(name, sizes, literal, [a], pos)
            except FormacError as e:
                raise res.locate(e, pos) from None

        return sub1

    gather = _gather(grp)

    def sub(res):
        args = gather(res)
        try:
            t = res.subscripted_terms.get((name, *args))
            if t is not None:
                return res.values_of[t]
            return res.ref1(name, sizes, literal, args, pos)
        except FormacError as e:
            raise res.locate(e, pos) from None

    return sub


def _value(entry, consumer_pos: int):
    """A stack entry as ``(closure, depth)``: a chain is materialised here; an
    error it raises is reported where it is consumed, as the stack machine does."""
    if type(entry) is _Chain:
        seq = canon.add_seq if entry.op == "+" else canon.mul_seq
        return _collect(seq, entry.fs, consumer_pos), entry.depth + 1
    return entry


def _operands(st: list, n: int, pos: int, depth: int) -> tuple[list, int]:
    """Take the top ``n`` entries off the stack: their closures, and the
    greatest of ``depth`` and their depths."""
    fs = []
    for x in st[len(st) - n:]:
        f, d = _value(x, pos)
        fs.append(f)
        if d > depth:
            depth = d
    del st[len(st) - n:]
    return fs, depth


def compile_expr(expr):
    """The closure that evaluates ``expr`` (``f(resolver) -> Term``), or None
    when the expression is deeper than :data:`MAX_DEPTH`."""
    st: list = []  # entries: (closure, depth) or _Chain
    for ins in expr.code:
        op = ins[0]
        pos = ins[1]
        if op == "ref":
            _, pos, name, sizes, literal, nimpl = ins
            if nimpl < 0 and not sizes:
                st.append((_name(name, pos), 1))
                continue  # depth 1
            depth = 0
            impl_fs = None
            if nimpl >= 0:
                impl_fs, depth = _operands(st, nimpl, pos, depth)
            group_fs: list = []
            for size in reversed(sizes):
                fs, depth = _operands(st, size, pos, depth)
                group_fs.append(fs)
            group_fs.reverse()
            st.append((_ref(name, sizes, literal, group_fs, impl_fs, pos), depth + 1))
        elif op == "num":
            try:
                t = num(ins[2])
            except FormacError:
                return None  # a literal that is no number (1E999): the stack machine says so
            st.append((_const(t), 1))
        elif op == "str":
            text = ins[2]
            st.append((_located(lambda res, text=text, pos=pos: res.string(text, pos), pos), 1))
        elif op == "neg":
            f, d = _value(st.pop(), pos)
            st.append((_neg(f, pos), d + 1))
        else:
            fb, db = _value(st.pop(), pos)
            a = st.pop()
            if op == "+" or op == "-" or op == "*":
                kind = "*" if op == "*" else "+"
                if type(a) is not _Chain or a.op != kind:
                    fa, da = _value(a, pos)
                    a = _Chain(kind, [fa], da)
                if op == "-":
                    fb, db = _neg(fb, pos), db + 1
                a.fs.append(fb)
                a.depth = max(a.depth, db)
                st.append(a)
            else:
                fa, da = _value(a, pos)
                st.append((_binary(canon.div if op == "/" else canon.power, fa, fb, pos),
                           max(da, db) + 1))
        top = st[-1]
        if (top.depth if type(top) is _Chain else top[1]) > MAX_DEPTH:
            return None  # give up early: the stack machine runs it
    f, depth = _value(st[0], expr.pos)
    return None if depth > MAX_DEPTH else f

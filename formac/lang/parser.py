"""The statement parser: ``.formac`` script text -> :class:`~formac.lang.ast.Program`.

Written in the style of CPython's ``tomllib``: one small ``parse_<rule>``
function per grammar rule, each taking the token index and returning
``(next index, node)``, and every error raised through the one factory
:func:`formac.lang.lexer.syntax_error`, so it names ``FILE:LINE:COLUMN``.
Expressions inside statements are parsed by :func:`formac.lang.expr.parse_expr`.

Grammar (the subset of PL/I-FORMAC that Appendix A of Levinson (1977) uses)::

    program   := statement* END-OF-INPUT
    statement := ";"
               | NAME ":" "PROCEDURE" ["OPTIONS" "(" "MAIN" ")"] ";" statement* "END" [NAME] ";"
               | NAME ":" "F_PROCEDURE" "(" NAME ("," NAME)* ")" ";" statement*
                 "F_END" [NAME] ";"
               | "DO" NAME "=" expr ("TO" expr | "BY" expr)+ ";" statement* "END" ";"
               | "LET" "(" item (";" item)* [";"] ")" ";"
               | "F_FUNCTION" "(" NAME ("," NAME)* ")" ";"
               | "F_RETURN" "(" expr ")" ";"
               | ("PRINT_OUT" | "PUNCH_F") "(" expr (";" expr)* ")" ";"
               | ("SAVE" | "ATOMIZE") "(" target (";" target)* ")" ";"
               | "PUT" "SKIP" ["(" expr ")"] ";"
               | "FORMAC_OPTIONS" ";"
    item      := "DIFF" "(" target ["," expr] ")" "=" "CHAIN" "(" expr ")"
               | target "=" expr
    target    := NAME ["(" expr ("," expr)* ")"]

Keywords are upper case, as in the paper.  DO loops, procedures and the
main procedure nest at most :data:`MAX_DEPTH` deep.  An F_PROCEDURE may only
appear at the top level or directly inside the main procedure.
"""

from __future__ import annotations

import difflib

from formac.core.term import acyclic
from formac.errors import FormacSyntaxError
from formac.lang import ast
from formac.lang.expr import Expr, parse_expr, subscripted_names
from formac.lang.lexer import Token, syntax_error, tokenize

__all__ = ["MAX_DEPTH", "parse_program"]

MAX_DEPTH = 32  # nesting of DO / procedures; keeps the interpreter's recursion bounded

STATEMENT_KEYWORDS = (
    "LET", "DO", "END", "F_END", "F_FUNCTION", "F_RETURN", "PRINT_OUT", "PUNCH_F", "SAVE",
    "ATOMIZE", "PUT", "FORMAC_OPTIONS",
)


class _Ctx:
    """What every parse function needs: the tokens, the text, and the options."""

    __slots__ = ("allow_expr", "loops", "source", "src", "ts")

    def __init__(self, ts: list, src: str, source: str | None, allow_expr: bool) -> None:
        self.ts = ts
        self.src = src
        self.source = source
        self.allow_expr = allow_expr
        self.loops = 0  # DO loops and procedures around the statement being parsed

    def error(self, pos: int, msg: str) -> FormacSyntaxError:
        return syntax_error(self.src, pos, msg, self.source)


class _Block:
    """The block being parsed: its kind (top, main, do, proc), the name and
    position of its opener, and how deep it is."""

    __slots__ = ("depth", "in_proc", "kind", "name", "pos")

    def __init__(self, kind: str, name: str | None, pos: int, depth: int, in_proc: bool) -> None:
        self.kind = kind
        self.name = name
        self.pos = pos
        self.depth = depth
        self.in_proc = in_proc


def found(tok: Token) -> str:
    """How an error message names the token it found."""
    if tok.kind == "END":
        return "the end of the input"
    if tok.kind == "STR":
        return f'"{tok.text}"'
    return repr(tok.text)


def is_op(tok: Token, text: str) -> bool:
    return tok.kind == "OP" and tok.text == text


def is_word(tok: Token, text: str) -> bool:
    return tok.kind == "NAME" and tok.text == text


def expect(ctx: _Ctx, i: int, text: str, after: str) -> int:
    """Skip the operator ``text`` at token ``i`` or fail saying what it follows."""
    tok = ctx.ts[i]
    if tok.kind != "OP" or tok.text != text:  # (is_op without a call: the commonest check)
        if is_op(tok, ")"):
            raise ctx.error(tok.pos, f"unbalanced ')': expected '{text}' {after}")
        raise ctx.error(tok.pos, f"expected '{text}' {after}, found {found(tok)}")
    return i + 1


def expect_word(ctx: _Ctx, i: int, word: str, after: str) -> int:
    tok = ctx.ts[i]
    if not is_word(tok, word):
        raise ctx.error(tok.pos, f"expected {word} {after}, found {found(tok)}")
    return i + 1


def parse_name(ctx: _Ctx, i: int, what: str) -> tuple[int, str]:
    tok = ctx.ts[i]
    if tok.kind != "NAME":
        raise ctx.error(tok.pos, f"expected {what}, found {found(tok)}")
    return i + 1, tok.text


def parse_expression(ctx: _Ctx, i: int) -> tuple[int, Expr]:
    return parse_expr(ctx.ts, i, ctx.src, ctx.source, ctx.loops > 0)


def parse_target(ctx: _Ctx, i: int) -> tuple[int, ast.Target]:
    """``NAME`` or ``NAME(expr, ...)``."""
    pos = ctx.ts[i].pos
    i, name = parse_name(ctx, i, "a variable name")
    subs: list[Expr] = []
    if is_op(ctx.ts[i], "("):
        i += 1
        while True:
            i, e = parse_expression(ctx, i)
            subs.append(e)
            tok = ctx.ts[i]
            if is_op(tok, ","):
                i += 1
                continue
            if is_op(tok, ")"):
                i += 1
                break
            raise ctx.error(tok.pos, f"expected ',' or ')' in the subscripts of {name}, "
                                     f"found {found(tok)}")
    return i, ast.Target(name, tuple(subs), pos)


def parse_let_item(ctx: _Ctx, i: int) -> tuple[int, ast.Assign | ast.ChainDecl]:
    ts = ctx.ts
    pos = ts[i].pos
    if is_word(ts[i], "DIFF") and is_op(ts[i + 1], "("):
        i, target = parse_target(ctx, i + 2)
        variable = None
        if is_op(ts[i], ","):
            i, variable = parse_expression(ctx, i + 1)
        i = expect(ctx, i, ")", "to close DIFF(")
        i = expect(ctx, i, "=", "after DIFF(...)")
        i = expect_word(ctx, i, "CHAIN", "after DIFF(...) =")
        i = expect(ctx, i, "(", "after CHAIN")
        i, e = parse_expression(ctx, i)
        i = expect(ctx, i, ")", "to close CHAIN(")
        return i, ast.ChainDecl(target, variable, e, pos)
    i, target = parse_target(ctx, i)
    i = expect(ctx, i, "=", f"after the LET target {target.name}")
    i, e = parse_expression(ctx, i)
    return i, ast.Assign(target, e, pos)


def parse_let(ctx: _Ctx, i: int) -> tuple[int, ast.Let]:
    pos = ctx.ts[i].pos
    i = expect(ctx, i + 1, "(", "after LET")
    items = []
    while True:
        i, item = parse_let_item(ctx, i)
        items.append(item)
        tok = ctx.ts[i]
        if is_op(tok, ";"):
            i += 1
            if is_op(ctx.ts[i], ")"):
                i += 1
                break
            continue
        if is_op(tok, ")"):
            i += 1
            break
        raise ctx.error(tok.pos, f"expected ';' or ')' in LET(...), found {found(tok)}")
    i = expect(ctx, i, ";", "after LET(...)")
    return i, ast.Let(tuple(items), pos)


def parse_do_head(ctx: _Ctx, i: int) -> tuple[int, tuple]:
    """``DO var = start TO stop [BY step];`` -> (var, start, stop, step)."""
    ts = ctx.ts
    i, var = parse_name(ctx, i + 1, "the loop variable after DO")
    i = expect(ctx, i, "=", f"after DO {var}")
    i, start = parse_expression(ctx, i)
    stop = step = None
    while ts[i].kind == "NAME" and ts[i].text in ("TO", "BY"):
        word = ts[i].text
        if (stop if word == "TO" else step) is not None:
            raise ctx.error(ts[i].pos, f"{word} given twice in DO {var}")
        i, e = parse_expression(ctx, i + 1)
        if word == "TO":
            stop = e
        else:
            step = e
    if stop is None:
        raise ctx.error(ts[i].pos, f"expected TO in DO {var} = ..., found {found(ts[i])}")
    i = expect(ctx, i, ";", f"after the DO {var} loop header")
    return i, (var, start, stop, step)


def parse_list(ctx: _Ctx, i: int, word: str, parse_item, seps=(";",)) -> tuple[int, list]:
    """``(item; item; ...)`` after ``word``: the items, and the index after ``)``."""
    i = expect(ctx, i, "(", f"after {word}")
    items = []
    while True:
        i, item = parse_item(ctx, i)
        items.append(item)
        tok = ctx.ts[i]
        if tok.kind == "OP" and tok.text in seps:
            i += 1
            continue
        if is_op(tok, ")"):
            return i + 1, items
        expected = " or ".join(f"'{sep}'" for sep in seps)
        raise ctx.error(tok.pos, f"expected {expected} or ')' in {word}(...), found {found(tok)}")


def parse_print_item(ctx: _Ctx, i: int) -> tuple[int, ast.PrintItem]:
    """An item of PRINT_OUT / PUNCH_F; one that is a plain (subscripted) name
    also keeps its target, for the ``NAME =`` label."""
    start = i
    i, e = parse_expression(ctx, i)
    target = None
    if ctx.ts[start].kind == "NAME":
        try:
            k, t = parse_target(ctx, start)
        except FormacSyntaxError:
            k, t = -1, None
        if k == i:
            target = t
    return i, ast.PrintItem(e, target, ctx.ts[start].pos)


def parse_print_items(ctx: _Ctx, i: int, word: str) -> tuple[int, tuple]:
    """``(expr; expr; ...);`` of PRINT_OUT / PUNCH_F."""
    i, items = parse_list(ctx, i, word, parse_print_item)
    i = expect(ctx, i, ";", f"after {word}(...)")
    return i, tuple(items)


def parse_targets(ctx: _Ctx, i: int, word: str) -> tuple[int, tuple]:
    """``(name; name(sub); ...);`` of SAVE / ATOMIZE."""
    i, targets = parse_list(ctx, i, word, parse_target)
    i = expect(ctx, i, ";", f"after {word}(...)")
    return i, tuple(targets)


def parse_names(ctx: _Ctx, i: int, word: str) -> tuple[int, tuple]:
    """``(NAME, NAME, ...)`` (``;`` also separates)."""
    i, names = parse_list(ctx, i, word, lambda c, k: parse_name(c, k, f"a name in {word}(...)"),
                          seps=(",", ";"))
    return i, tuple(names)


def parse_put(ctx: _Ctx, i: int) -> tuple[int, ast.PutSkip]:
    pos = ctx.ts[i].pos
    i = expect_word(ctx, i + 1, "SKIP", "after PUT (only PUT SKIP is supported)")
    count = None
    if is_op(ctx.ts[i], "("):
        i, count = parse_expression(ctx, i + 1)
        i = expect(ctx, i, ")", "to close PUT SKIP(")
    i = expect(ctx, i, ";", "after PUT SKIP")
    return i, ast.PutSkip(count, pos)


def parse_labelled(ctx: _Ctx, i: int, blk: _Block) -> tuple[int, ast.Statement]:
    """``NAME: PROCEDURE ...`` or ``NAME: F_PROCEDURE(...)`` with its body."""
    ts = ctx.ts
    tok = ts[i]
    label = tok.text
    word = ts[i + 2]
    if is_word(word, "PROCEDURE") or is_word(word, "PROC"):
        i += 3
        if is_word(ts[i], "OPTIONS"):
            i = expect(ctx, i + 1, "(", "after OPTIONS")
            i = expect_word(ctx, i, "MAIN", "in OPTIONS(")
            i = expect(ctx, i, ")", "to close OPTIONS(MAIN")
        i = expect(ctx, i, ";", f"after {label}: PROCEDURE")
        i, body, _ = parse_block(ctx, i,
                                 _Block("main", label, tok.pos, blk.depth + 1, blk.in_proc))
        return i, ast.MainProcedure(label, body, tok.pos)
    if is_word(word, "F_PROCEDURE"):
        if blk.kind not in ("top", "main"):
            raise ctx.error(tok.pos, f"the F_PROCEDURE {label} must not be inside a DO loop "
                                     "or another procedure")
        i, params = parse_names(ctx, i + 3, "F_PROCEDURE")
        i = expect(ctx, i, ";", f"after {label}: F_PROCEDURE(...)")
        inner = _Block("proc", label, tok.pos, blk.depth + 1, True)
        i, body, end_pos = parse_block(ctx, i, inner)
        return i, ast.FProcedure(label, params, body, tok.pos, end_pos)
    raise ctx.error(word.pos, f"expected PROCEDURE or F_PROCEDURE after the label {label}:, "
                              f"found {found(word)}")


def parse_statement(ctx: _Ctx, i: int, blk: _Block) -> tuple[int, ast.Statement]:
    """One statement (not END or F_END, which :func:`parse_block` handles)."""
    ts = ctx.ts
    tok = ts[i]
    if is_op(tok, ";"):
        return i + 1, ast.Null(tok.pos)
    if tok.kind == "NAME":
        w = tok.text
        if is_op(ts[i + 1], ":"):
            return parse_labelled(ctx, i, blk)
        if w == "LET" and is_op(ts[i + 1], "("):
            return parse_let(ctx, i)
        if w == "DO" and ts[i + 1].kind == "NAME":
            i, (var, start, stop, step) = parse_do_head(ctx, i)
            i, body, _ = parse_block(ctx, i,
                                     _Block("do", var, tok.pos, blk.depth + 1, blk.in_proc))
            return i, ast.Do(var, start, stop, step, body, tok.pos)
        if w == "F_FUNCTION":
            i, names = parse_names(ctx, i + 1, "F_FUNCTION")
            i = expect(ctx, i, ";", "after F_FUNCTION(...)")
            return i, ast.FFunction(names, tok.pos)
        if w == "F_RETURN":
            if not blk.in_proc:
                raise ctx.error(tok.pos, "F_RETURN outside an F_PROCEDURE")
            i = expect(ctx, i + 1, "(", "after F_RETURN")
            i, e = parse_expression(ctx, i)
            i = expect(ctx, i, ")", "to close F_RETURN(")
            i = expect(ctx, i, ";", "after F_RETURN(...)")
            return i, ast.FReturn(e, tok.pos)
        if w == "PRINT_OUT":
            i, items = parse_print_items(ctx, i + 1, w)
            return i, ast.PrintOut(items, tok.pos)
        if w == "PUNCH_F":
            i, items = parse_print_items(ctx, i + 1, w)
            return i, ast.PunchF(items, tok.pos)
        if w == "SAVE":
            i, targets = parse_targets(ctx, i + 1, w)
            return i, ast.Save(targets, tok.pos)
        if w == "ATOMIZE":
            i, targets = parse_targets(ctx, i + 1, w)
            return i, ast.Atomize(targets, tok.pos)
        if w == "PUT":
            return parse_put(ctx, i)
        if w == "FORMAC_OPTIONS":
            i = expect(ctx, i + 1, ";", "after FORMAC_OPTIONS")
            return i, ast.FormacOptions(tok.pos)
    if ctx.allow_expr and tok.kind != "END":
        i, e = parse_expression(ctx, i)
        i = expect(ctx, i, ";", "after the expression")
        return i, ast.ExprStmt(e, tok.pos)
    if tok.kind == "END":
        raise ctx.error(tok.pos, "expected a statement, found the end of the input")
    hint = ""
    if tok.kind == "NAME":
        close = difflib.get_close_matches(tok.text.upper(), STATEMENT_KEYWORDS, n=1, cutoff=0.7)
        if close:
            hint = f"; did you mean {close[0]}?" + (
                " (keywords are upper case)" if close[0] == tok.text.upper() else "")
    raise ctx.error(tok.pos, f"expected a statement (LET, DO, PRINT_OUT, ...), found "
                             f"{found(tok)}{hint}")


def _unclosed(ctx: _Ctx, blk: _Block) -> FormacSyntaxError:
    if blk.kind == "do":
        return ctx.error(blk.pos, f"DO {blk.name} has no matching END;")
    if blk.kind == "proc":
        return ctx.error(blk.pos, f"F_PROCEDURE {blk.name} has no matching F_END {blk.name};")
    return ctx.error(blk.pos, f"PROCEDURE {blk.name} has no matching END {blk.name};")


def parse_end(ctx: _Ctx, i: int, blk: _Block) -> int:
    """``END [NAME];`` or ``F_END [NAME];`` closing ``blk``; the index after it."""
    ts = ctx.ts
    tok = ts[i]
    closer = "F_END" if blk.kind == "proc" else "END"
    if blk.kind == "top":
        opener = "F_PROCEDURE" if tok.text == "F_END" else "DO or PROCEDURE"
        raise ctx.error(tok.pos, f"{tok.text} without a matching {opener}")
    if tok.text != closer:
        if blk.kind == "proc":
            raise ctx.error(tok.pos, f"expected F_END {blk.name}; to close the F_PROCEDURE, "
                                     "found END")
        inside = f"DO {blk.name}" if blk.kind == "do" else f"PROCEDURE {blk.name}"
        raise ctx.error(tok.pos, f"F_END inside {inside} (F_END closes an F_PROCEDURE)")
    i += 1
    last = tok
    if ts[i].kind == "NAME" and (is_op(ts[i + 1], ";") or (
            ts[i].text == blk.name and blk.kind != "do")):  # END NAME;
        name = ts[i].text
        if name != blk.name or blk.kind == "do":
            if blk.kind == "do":
                raise _unclosed(ctx, blk)
            raise ctx.error(ts[i].pos, f"{closer} {name} does not match {blk.name}")
        last = ts[i]
        i += 1
    if not is_op(ts[i], ";"):
        # the ';' that ends the END is missing: say so where it belongs, right
        # after the END (not at the DO, nor at the statement that follows)
        what = closer if last is tok else f"{closer} {last.text}"
        raise ctx.error(last.pos + len(last.text), f"expected ';' after {what}, found "
                                                   f"{found(ts[i])}")
    return i + 1


def parse_block(ctx: _Ctx, i: int, blk: _Block) -> tuple[int, tuple, int]:
    """Statements up to and including the END that closes ``blk``: the index
    after it, the statements, and the position of the END (or F_END)."""
    if blk.depth > MAX_DEPTH:
        raise ctx.error(blk.pos, f"blocks nested more than {MAX_DEPTH} deep")
    ts = ctx.ts
    body = []
    loop = blk.kind == "do" or blk.kind == "proc"
    ctx.loops += loop
    try:
        while True:
            tok = ts[i]
            if tok.kind == "END":
                if blk.kind == "top":
                    return i, tuple(body), tok.pos
                raise _unclosed(ctx, blk)
            if tok.kind == "NAME" and tok.text in ("END", "F_END") and not is_op(ts[i + 1], ":"):
                return parse_end(ctx, i, blk), tuple(body), tok.pos
            i, st = parse_statement(ctx, i, blk)
            body.append(st)
    finally:
        ctx.loops -= loop


def parse_program(src: str, source: str | None = None, *,
                  allow_expr: bool = False) -> ast.Program:
    """Parse a whole script.

    Parameters
    ----------
    src : str
        The script text.
    source : str, optional
        Its name in error messages (a file name, ``<repl>``).
    allow_expr : bool
        Accept a bare expression as a statement (the REPL does).

    Returns
    -------
    Program

    Raises
    ------
    FormacSyntaxError
        With the line and column of the first error.

    Examples
    --------
    >>> p = parse_program("LET(X1 = C*(A+B)**3); PRINT_OUT(X1);")
    >>> [type(s).__name__ for s in p.body]
    ['Let', 'PrintOut']
    """
    return _parse_program(src, source, allow_expr)


@acyclic  # a parse makes thousands of objects that form no cycles: no collection
def _parse_program(src: str, source: str | None, allow_expr: bool) -> ast.Program:
    ts = tokenize(src, source)
    ctx = _Ctx(ts, src, source, allow_expr)
    _, body, _ = parse_block(ctx, 0, _Block("top", None, 0, 0, False))
    return ast.Program(body, src, source, frozenset(subscripted_names(ts)))

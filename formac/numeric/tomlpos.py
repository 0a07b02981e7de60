"""Line and column of every key and value of a TOML document.

``tomllib`` reports positions for syntax errors only; a scene's *value* errors
(an unknown effect, a negative coefficient) need them too.  :func:`positions`
scans a document that ``tomllib`` has already accepted and records where each
table header, key and value starts, by path: ``("effects",
"hinge_friction", "c")`` for a key, the same path plus element indices for
array elements (``("initial", "u", 3)``); arrays of tables get their index
in the path (``("rotors", 0, "name")``).

The scanner follows TOML's grammar only as far as needed to stay in step with
it (strings of the four kinds, arrays and inline tables across lines,
comments, dotted and quoted keys); it does not check the document, which
``tomllib`` has done.
"""

from __future__ import annotations

import re

__all__ = ["Positions", "positions"]

_BARE = re.compile(r"[A-Za-z0-9_-]+")
_DATE_TIME = re.compile(r"\d{4}-\d{2}-\d{2}[ ]\d")
_SCALAR_END = set(",]}#\n\r \t")


class Positions:
    """Where things are: ``key(path)`` and ``value(path)`` give ``(line, column)``
    (1-based) of a key or table header, and of a value or array element."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.keys: dict[tuple, int] = {}
        self.values: dict[tuple, int] = {}
        self._starts = [0] + [m.end() for m in re.finditer(r"\n", text)]

    def _line_col(self, offset: int) -> tuple[int, int]:
        lo, hi = 0, len(self._starts) - 1
        while lo < hi:  # the last line start <= offset
            mid = (lo + hi + 1) // 2
            if self._starts[mid] <= offset:
                lo = mid
            else:
                hi = mid - 1
        return lo + 1, offset - self._starts[lo] + 1

    def key(self, path: tuple) -> tuple[int, int] | None:
        """Position of the key (or table header) at ``path``, or of its nearest
        recorded parent; None if there is none."""
        for n in range(len(path), 0, -1):
            p = tuple(path[:n])
            if p in self.keys:
                return self._line_col(self.keys[p])
        return None

    def value(self, path: tuple) -> tuple[int, int] | None:
        """Position of the value at ``path``, else of its key, else of the
        nearest parent."""
        path = tuple(path)
        if path in self.values:
            return self._line_col(self.values[path])
        return self.key(path) if path not in self.keys else self._line_col(self.keys[path])


def positions(text: str) -> Positions:
    """Scan ``text`` (valid TOML) and return its :class:`Positions`."""
    pos = Positions(text)
    _Scanner(text, pos).run()
    return pos


class _Scanner:
    def __init__(self, text: str, pos: Positions) -> None:
        self.s = text
        self.i = 0
        self.pos = pos
        self.aot: dict[tuple, int] = {}

    # -- low level ----------------------------------------------------------------------
    def peek(self, k: int = 0) -> str:
        j = self.i + k
        return self.s[j] if j < len(self.s) else ""

    def skip_ws(self, newlines: bool = False) -> None:
        while self.i < len(self.s):
            c = self.s[self.i]
            if c in " \t" or (newlines and c in "\r\n"):
                self.i += 1
            elif c == "#" and newlines:
                while self.i < len(self.s) and self.s[self.i] != "\n":
                    self.i += 1
            else:
                return

    def skip_string(self) -> str:
        """Skip a string at ``i`` and return its value (escapes left as written,
        enough for keys)."""
        s, i = self.s, self.i
        for q in ('"""', "'''"):
            if s.startswith(q, i):
                end = s.find(q, i + 3)
                while q == '"""' and end > 0 and _escaped(s, end):
                    end = s.find(q, end + 1)
                while s.startswith(q[0], end + 3):  # up to two quotes may end the body
                    end += 1
                self.i = end + 3
                return s[i + 3:end]
        q = s[i]
        j = i + 1
        while s[j] != q or (q == '"' and _escaped(s, j)):
            j += 1
        self.i = j + 1
        return s[i + 1:j]

    def key_path(self) -> tuple:
        parts = []
        while True:
            self.skip_ws()
            if self.peek() in "\"'":
                parts.append(self.skip_string())
            else:
                m = _BARE.match(self.s, self.i)
                parts.append(m.group())
                self.i = m.end()
            self.skip_ws()
            if self.peek() != ".":
                return tuple(parts)
            self.i += 1

    # -- the document -------------------------------------------------------------------
    def run(self) -> None:
        table: tuple = ()
        while True:
            self.skip_ws(newlines=True)
            if self.i >= len(self.s):
                return
            start = self.i
            if self.peek() == "[":
                double = self.peek(1) == "["
                self.i += 2 if double else 1
                table = self._header(self.key_path(), double)
                self.i += 2 if double else 1
                self.pos.keys.setdefault(table, start)
                continue
            self.pair(table)

    def _header(self, raw: tuple, double: bool) -> tuple:
        """The path of a table header: an array of tables contributes the index
        of its current (for ``[[...]]``: its new) element."""
        out: list = []
        for k, part in enumerate(raw):
            out.append(part)
            here = tuple(out)
            if double and k == len(raw) - 1:
                self.aot[here] = self.aot.get(here, -1) + 1
                out.append(self.aot[here])
            elif here in self.aot:
                out.append(self.aot[here])
        return tuple(out)

    def pair(self, table: tuple) -> None:
        """``key = value`` in ``table``: the key's and the value's places."""
        start = self.i
        path = table + self.key_path()
        self.pos.keys[path] = start
        self.skip_ws()
        self.i += 1  # "="
        self.skip_ws()
        self.value(path)

    def value(self, path: tuple) -> None:
        self.pos.values[path] = self.i
        c = self.peek()
        if c in "\"'":
            self.skip_string()
        elif c == "[":
            self.i += 1
            k = 0
            while True:
                self.skip_ws(newlines=True)
                if self.peek() == "]":
                    self.i += 1
                    return
                self.value((*path, k))
                k += 1
                self.skip_ws(newlines=True)
                if self.peek() == ",":
                    self.i += 1
        elif c == "{":
            self.i += 1
            while True:
                self.skip_ws()
                if self.peek() == "}":
                    self.i += 1
                    return
                self.pair(path)
                self.skip_ws()
                if self.peek() == ",":
                    self.i += 1
        else:
            if _DATE_TIME.match(self.s, self.i):
                self.i += 11  # a date, a space, then the time
            while self.i < len(self.s) and self.s[self.i] not in _SCALAR_END:
                self.i += 1


def _escaped(s: str, j: int) -> bool:
    """Whether the quote at ``j`` is escaped by an odd number of backslashes."""
    n = 0
    while j - 1 - n >= 0 and s[j - 1 - n] == "\\":
        n += 1
    return n % 2 == 1

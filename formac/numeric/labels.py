"""Model names: labels like ``"BETA(1)"``, families like ``BETA``, and lookups.

A model names its coordinates, speeds, parameters and outputs by their
one-line formac text: an atom ``"MB"`` or a subscripted name ``"BETA(1)"``,
``"X(1,2)"``.  The members of a *family* share a base name (``BETA(1)``,
``BETA(2)``, ``BETA(3)``); wherever a name is looked up (parameters, initial
values, result fields) the base name stands for the whole family, in
subscript order.  (numpy-free.)
"""

from __future__ import annotations

from formac.core.labels import split

__all__ = ["Names", "split"]


class Names:
    """An ordered set of labels and the families among them.

    ``positions(name)`` is ``(i,)`` for a label, the members' positions in
    subscript order for a family's base name, and None otherwise; an exact
    label wins over a family of the same base name.
    """

    def __init__(self, labels) -> None:
        self.labels = tuple(labels)
        self.index = {label: i for i, label in enumerate(self.labels)}
        if len(self.index) != len(self.labels):
            dup = sorted({x for x in self.labels if self.labels.count(x) > 1})
            raise ValueError(f"the names {', '.join(dup)} occur more than once")
        families: dict[str, list] = {}
        for i, label in enumerate(self.labels):
            base, idx = split(label)
            if idx:
                families.setdefault(base, []).append((idx, i))
        self.families = {b: tuple(sorted(m)) for b, m in families.items()}

    def __len__(self) -> int:
        return len(self.labels)

    def __contains__(self, name) -> bool:
        return self.positions(name) is not None

    def positions(self, name: str) -> tuple[int, ...] | None:
        if name in self.index:
            return (self.index[name],)
        members = self.families.get(name)
        return None if members is None else tuple(i for _, i in members)

    def is_family(self, name: str) -> bool:
        return name not in self.index and name in self.families

    def shape(self, base: str) -> tuple[int, ...] | None:
        """The dimensions of a family whose subscripts fill a grid from 1
        (``H(1)..H(3)`` -> ``(3,)``, ``X(1,1)..X(2,2)`` -> ``(2, 2)``), else None."""
        members = self.families.get(base)
        if not members:
            return None
        ranks = {len(idx) for idx, _ in members}
        if len(ranks) != 1:
            return None
        (rank,) = ranks
        dims = tuple(max(idx[k] for idx, _ in members) for k in range(rank))
        count = 1
        for d in dims:
            count *= d
        if count != len(members) or any(min(idx) < 1 for idx, _ in members):
            return None
        return dims

    def describe(self) -> str:
        """The labels for a message: ``"MB, MR, BETA(1..3)"``."""
        out, seen = [], set()
        for label in self.labels:
            base, idx = split(label)
            if len(idx) == 1 and base not in self.index and self.shape(base):
                if base not in seen:
                    seen.add(base)
                    out.append(f"{base}(1..{self.shape(base)[0]})")
                continue
            out.append(label)
        return ", ".join(out) or "none"

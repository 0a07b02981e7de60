"""SAVE's work file holds UTF-8 text: places are byte offsets and sizes, so
non-ASCII text read back is whole, and what comes after it is found where it
was written."""

from __future__ import annotations

from formac.lang.workfile import WorkFile

TEXTS = ["Ü\n", "A+B\n", "θ*ω**2 + √X\n", "C\n", "€€€\n", "Q.(T)\n"]


def test_non_ascii_texts_and_those_after_them_read_back_whole():
    w = WorkFile()
    try:
        places = [w.append(t) for t in TEXTS]
        # the offsets are the running sums of the UTF-8 sizes (Ü is 2 bytes, θ ω √ 2-3, € 3)
        sizes = [len(t.encode("utf-8")) for t in TEXTS]
        assert sizes == [3, 4, 16, 2, 10, 6]
        assert places == [(sum(sizes[:i]), sizes[i]) for i in range(len(TEXTS))]
        assert [w.read(p) for p in reversed(places)] == TEXTS[::-1]
        with open(w.path, "rb") as f:
            assert f.read() == "".join(TEXTS).encode("utf-8")
        # appending after reads still goes to the end
        last = w.append("Ж\n")
        assert last == (sum(sizes), 3) and w.read(last) == "Ж\n"
        assert w.read(places[2]) == TEXTS[2]
    finally:
        w.close()

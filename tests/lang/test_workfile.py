"""SAVE's work file (formac.lang.workfile): places, reading back, removal."""

import os

from formac.lang.workfile import WorkFile


def test_appended_texts_read_back_from_their_places_and_close_removes_the_file():
    w = WorkFile()
    assert w.path is None  # nothing written, no file
    a = w.append("A+B\n")
    b = w.append("SIN(Q.(T))*Ü\n")  # non-ASCII: places are in bytes
    assert a == (0, 4) and b[0] == 4
    w.flush()
    with open(w.path, encoding="utf-8") as f:
        assert f.read() == "A+B\nSIN(Q.(T))*Ü\n"
    assert w.read(b) == "SIN(Q.(T))*Ü\n" and w.read(a) == "A+B\n"
    path = w.path
    w.close()
    assert not os.path.exists(path) and w.path is None
    c = w.append("C\n")  # usable again: a new file
    assert c == (0, 2) and w.read(c) == "C\n"
    w.close()


def test_appends_after_reads_go_to_the_end():
    w = WorkFile()
    a = w.append("ONE\n")
    assert w.read(a) == "ONE\n"  # the file's position is now after ONE, not at its end ...
    b = w.append("TWO\n")
    assert w.read(a) == "ONE\n"  # ... and here at its start
    c = w.append("THREE\n")
    assert (a, b, c) == ((0, 4), (4, 4), (8, 6))
    assert [w.read(p) for p in (c, b, a)] == ["THREE\n", "TWO\n", "ONE\n"]
    w.flush()
    with open(w.path, encoding="utf-8") as f:
        assert f.read() == "ONE\nTWO\nTHREE\n"
    w.close()


def test_a_read_comes_from_the_file_not_from_memory():
    w = WorkFile()
    place = w.append("AB\n")
    w.flush()
    with open(w.path, "r+b") as f:  # change the file behind the WorkFile's back
        f.write(b"XY\n")
    assert w.read(place) == "XY\n"
    w.close()


def test_a_dropped_work_file_removes_itself():
    w = WorkFile()
    w.append("A\n")
    path = w.path
    del w
    assert not os.path.exists(path)


def test_without_pread_appends_after_reads_still_go_to_the_end(monkeypatch):
    # the fallback for systems without os.pread (Windows) moves the position to
    # read; the places below are counted by hand, as in the test above
    import formac.lang.workfile as workfile

    monkeypatch.setattr(workfile, "_pread", workfile._seek_read)
    w = WorkFile()
    a = w.append("ONE\n")
    assert w.read(a) == "ONE\n"
    b = w.append("TWO\n")
    assert w.read(a) == "ONE\n"
    c = w.append("THREE\n")
    assert (a, b, c) == ((0, 4), (4, 4), (8, 6))
    with open(w.path, encoding="utf-8") as f:
        assert f.read() == "ONE\nTWO\nTHREE\n"
    w.close()

"""Line and column of keys, values and array elements of a TOML document."""

from formac.numeric.tomlpos import positions


def test_positions_of_keys_values_and_elements():
    text = ('[a]\nx = 1  # c\n"q.k" = \'s\'\n[b.c]\nv = [1,\n  2, { z = 3 }]\n'
            "m = \"\"\"two\nlines\"\"\"\nn = 4\n[[r]]\nk = 1\n[[r]]\nk = 2\n")
    pos = positions(text)
    assert pos.key(("a",)) == (1, 1) and pos.value(("a", "x")) == (2, 5)
    assert pos.value(("a", "q.k")) == (3, 9)
    assert pos.key(("b", "c")) == (4, 1)
    assert pos.value(("b", "c", "v", 1)) == (6, 3)
    assert pos.value(("b", "c", "v", 2, "z")) == (6, 12)
    assert pos.value(("b", "c", "n")) == (9, 5)
    assert pos.value(("r", 1, "k")) == (13, 5) and pos.value(("r", 0, "k")) == (11, 5)
    assert pos.value(("nowhere",)) is None

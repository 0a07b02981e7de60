"""Model names: labels, families, their shapes and descriptions."""

import pytest

from formac.numeric.labels import Names, split


def test_split():
    assert split("BETA(1)") == ("BETA", (1,))
    assert split("X(1, 2)") == ("X", (1, 2))
    assert split("KE") == ("KE", ())
    assert split("2x") == ("2x", ())


def test_families_and_positions():
    n = Names(["MB", "BETA(1)", "BETA(2)", "BETA(3)", "X(1,1)", "X(1,2)", "X(2,1)", "X(2,2)",
               "H(1)", "H(3)"])
    assert n.positions("MB") == (0,) and n.positions("BETA") == (1, 2, 3)
    assert n.positions("BETA(2)") == (2,) and n.positions("NONE") is None
    assert n.shape("BETA") == (3,) and n.shape("X") == (2, 2) and n.shape("H") is None
    assert n.describe() == "MB, BETA(1..3), X(1,1), X(1,2), X(2,1), X(2,2), H(1), H(3)"
    assert "BETA" in n and n.is_family("BETA") and not n.is_family("MB")


def test_an_exact_label_wins_over_a_family():
    n = Names(["E", "E(1)", "E(2)"])
    assert n.positions("E") == (0,) and n.shape("E") == (2,)


def test_duplicates_are_refused():
    with pytest.raises(ValueError, match="U occur more than once"):
        Names(["U", "Q", "U"])

"""The numpy printer with arrays that are not square: a ``Z(2,3)`` output and
an ``M(3,2)`` input keep their axes apart (``M(I,J)`` is ``M[I-1][J-1]``,
rows first), for one state and for a batch, and entries never assigned are 0.
The expected arrays are written out by hand from the deck."""

from __future__ import annotations

import numpy as np

from formac import parse
from formac.printing import numpy_code

DECK = [
    ("Z(1,3)", parse("A")),
    ("Z(2,1)", parse("B*M(1,2)")),
    ("Z(2,3)", parse("M(3,2) - M(2,1)")),
    ("W(3)", parse("M(3,1)")),
]


def generated():
    namespace: dict = {}
    exec(compile(numpy_code.function_source(DECK, name="f"), "<numpy shapes>", "exec"), namespace)
    return namespace["f"]


def hand(a, b, m):
    """Z and W from the deck, by hand: m[i][j] is M(i+1, j+1)."""
    z = [[0.0, 0.0, a], [b * m[0][1], 0.0, m[2][1] - m[1][0]]]
    w = [0.0, 0.0, m[2][0]]
    return np.array(z), np.array(w)


M = np.array([[1.0, 2.0], [3.0, 5.0], [7.0, 11.0]])  # 3 rows, 2 columns


def test_a_non_square_input_and_output_for_one_state():
    z, w = generated()(0.5, -2.0, M)
    assert z.shape == (2, 3) and w.shape == (3,)
    want_z, want_w = hand(0.5, -2.0, M)
    # Z(1,3) = A, Z(2,1) = B*M(1,2) = -4, Z(2,3) = M(3,2) - M(2,1) = 11 - 3
    assert z.tolist() == [[0.0, 0.0, 0.5], [-4.0, 0.0, 8.0]] == want_z.tolist()
    assert w.tolist() == [0.0, 0.0, 7.0] == want_w.tolist()


def test_a_non_square_input_and_output_for_a_batch():
    n = 4
    a = np.linspace(-1.0, 1.0, n)
    b = np.full(n, 3.0)
    m = M[:, :, None] * np.arange(1, n + 1)  # shape (3, 2, n): the batch axis trails
    z, w = generated()(a, b, m)
    assert z.shape == (2, 3, n) and w.shape == (3, n)
    for k in range(n):
        want_z, want_w = hand(a[k], b[k], m[:, :, k])
        np.testing.assert_array_equal(z[..., k], want_z)
        np.testing.assert_array_equal(w[..., k], want_w)


# Z(1) = SIN(A)*B, Z(2) = SIN(A)*C + 1, counted by hand: without CSE 1 add, 2
# multiplies, 2 calls of SIN, 2 assignments; with T1 = SIN(A), 1 call and 3
# assignments
SHARED = [("Z(1)", parse("SIN(A)*B")), ("Z(2)", parse("SIN(A)*C+1"))]
WITH_CSE = "1 adds/subtracts, 2 multiplies, 0 divides, 1 function calls, 3 assignments"
WITHOUT_CSE = "1 adds/subtracts, 2 multiplies, 0 divides, 2 function calls, 2 assignments"


def test_the_operation_counts_of_both_forms_and_which_is_this_code():
    for cse in (True, False):
        src = numpy_code.function_source(SHARED, name="f", cse=cse)
        lines = [line.strip() for line in src.splitlines()]
        mark = {True: " (this code):", False: ":"}
        with_at = lines.index("# Operation count with CSE" + mark[cse])
        without_at = lines.index("# Operation count without CSE" + mark[not cse])
        assert lines[with_at + 1] == "#   " + WITH_CSE
        assert lines[without_at + 1] == "#   " + WITHOUT_CSE

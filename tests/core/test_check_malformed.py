"""The canonical-form check refuses malformed names and a float base under
a power, each for its own named rule."""

from __future__ import annotations

from fractions import Fraction

import pytest

from formac.core import num
from formac.core.term import MUL, SYM
from tests.core.test_check import broken


@pytest.mark.parametrize(("head", "args", "why"), [
    (SYM, ("", ()), "a name is a non-empty string"),
    (SYM, ("CK_M", ("1",)), "subscripts are a tuple of ints"),
    # 2.0**(1/2) is the float 1.414..., never a power
    (MUL, (1, ((num(2.0), Fraction(1, 2)),)), "a float to a power is folded"),
])
def test_malformed_terms_are_refused_for_their_rule(head, args, why):
    broken(head, args, why)

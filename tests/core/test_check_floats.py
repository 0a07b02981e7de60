"""The canonical-form check with floats: canonical terms that hold floats
pass, and a float exponent that is a whole number is refused where an
integer one would be."""

from __future__ import annotations

import pytest

from formac import parse
from formac.core import check_tree, num
from formac.core.term import POW
from tests.core.test_check import HI, LO, broken


@pytest.mark.parametrize("text", [
    "A+0.5", "A+1.0", "A-2.0", "2.0*A", "1.5+0.5*A*B", "(2*A)**0.5", "(A*B)**1.5",
    "SIN(0.5*A)+1.0", "2.5*A**(1/2)",
])
def test_canonical_terms_with_floats_pass(text):
    check_tree(parse(text))


def test_a_whole_float_exponent_of_a_product_is_refused():
    # (X*Y)**2.0 is the product X**2*Y**2, as (X*Y)**2 is
    broken(POW, (LO * HI, num(2.0)), "a numeric power is a product's pair")

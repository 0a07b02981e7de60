"""The examples in the docstrings of the language modules still hold."""

import doctest

import pytest

from formac.lang import interp, parser, repl
from formac.printing import twod


@pytest.mark.parametrize("module", [parser, interp, repl, twod], ids=lambda m: m.__name__)
def test_docstring_examples(module):
    result = doctest.testmod(module)
    assert result.attempted > 0
    assert result.failed == 0

"""The examples in the kernel's and the printers' docstrings still hold."""

import doctest
import importlib

import pytest

MODULES = ["formac", "formac.ops.expand", "formac.ops.replace", "formac.printing.emit",
           "formac.printing.latex", "formac.errors", "formac.cli"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0
    assert result.failed == 0

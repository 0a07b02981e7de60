"""Fixtures of the code-generation tests."""

from __future__ import annotations

import pytest

import formac
from formac.core.functions import FUNCTIONS, FunctionSpec


@pytest.fixture
def unknown_function(monkeypatch):
    """``FOO(A)``, made with ``FOO`` put in the kernel's function registry for
    the test only: a function that the printers have no name for."""
    monkeypatch.setitem(FUNCTIONS, "FOO", FunctionSpec("FOO", 1, None, lambda v: None, abs))
    return formac.fn("FOO", formac.sym("A"))

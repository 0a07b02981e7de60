"""Fixtures of the numerics hard cases: one derived rotor model per session."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(scope="session")
def model(tmp_path_factory):
    """The paper's rotor model, derived into a temporary cache (``FORMAC_CACHE``)."""
    from rotor_example import load_model

    old = os.environ.get("FORMAC_CACHE")
    os.environ["FORMAC_CACHE"] = str(tmp_path_factory.mktemp("formac-cache"))
    try:
        yield load_model()
    finally:
        if old is None:
            os.environ.pop("FORMAC_CACHE", None)
        else:
            os.environ["FORMAC_CACHE"] = old

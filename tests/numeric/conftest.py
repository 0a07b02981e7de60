"""Fixtures of the numeric layer's tests: hand-written model folders."""

from __future__ import annotations

import pytest

from formac.numeric.model import Model
from tests.numeric import folders


@pytest.fixture(scope="session")
def system(tmp_path_factory):
    """``system(name, **metadata changes) -> Model`` from :mod:`folders`."""
    made = {}

    def make(name, **changes):
        key = (name, repr(sorted(changes.items())))
        if key not in made:
            where = tmp_path_factory.mktemp(name)
            made[key] = Model.load(folders.write(where, name, **changes))
        return made[key]

    return make

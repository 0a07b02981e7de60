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


@pytest.fixture
def where(tmp_path):
    """A scratch folder holding every system of :mod:`folders`, each in its
    folder of that name (scenes there name them as models)."""
    for name in folders.SYSTEMS:
        folders.write(tmp_path / name, name)
    return tmp_path


@pytest.fixture(scope="session")
def paper_rotor(tmp_path_factory):
    """The paper's rotor (:mod:`paper_rotor`), derived into a scratch folder."""
    from tests.numeric.paper_rotor import paper_rotor

    return paper_rotor(tmp_path_factory.mktemp("paper-rotor"))

"""Fixtures of the numeric layer's tests: hand-written model folders."""

from __future__ import annotations

import os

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


@pytest.fixture(scope="session")
def rotor(tmp_path_factory):
    """The paper's rotor as a model folder (:mod:`rotor_folder`) and today's
    rotor_example model it was made from, derived into a temporary cache."""
    from rotor_example import load_model
    from tests.numeric.rotor_folder import write_rotor_folder

    old = os.environ.get("FORMAC_CACHE")
    os.environ["FORMAC_CACHE"] = str(tmp_path_factory.mktemp("formac-cache"))
    try:
        legacy = load_model()
        folder = write_rotor_folder(tmp_path_factory.mktemp("rotor"), legacy)
        yield Model.load(folder), legacy
    finally:
        if old is None:
            os.environ.pop("FORMAC_CACHE", None)
        else:
            os.environ["FORMAC_CACHE"] = old


@pytest.fixture
def where(tmp_path):
    """A scratch folder holding every system of :mod:`folders`, each in its
    folder of that name (scenes there name them as models)."""
    for name in folders.SYSTEMS:
        folders.write(tmp_path / name, name)
    return tmp_path


@pytest.fixture(scope="session")
def paper_rotor(tmp_path_factory):
    """The paper's rotor as a Model (:mod:`paper_rotor`), derived into a
    temporary cache."""
    from tests.numeric.paper_rotor import paper_rotor_folder

    old = os.environ.get("FORMAC_CACHE")
    os.environ["FORMAC_CACHE"] = str(tmp_path_factory.mktemp("formac-cache"))
    try:
        yield Model.load(paper_rotor_folder(tmp_path_factory.mktemp("paper-rotor")))
    finally:
        if old is None:
            os.environ.pop("FORMAC_CACHE", None)
        else:
            os.environ["FORMAC_CACHE"] = old

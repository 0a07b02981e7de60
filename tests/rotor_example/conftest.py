"""Each test module of the rotor derives into a scratch cache of its own."""

import pytest


@pytest.fixture(scope="module", autouse=True)
def cache(tmp_path_factory):
    """``FORMAC_CACHE`` for the module (restored after it)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("FORMAC_CACHE", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()

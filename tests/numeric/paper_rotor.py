"""The paper's rotor spacecraft as a model folder, for the tests of batches and
sweeps and for ``benchmarks/sweep.py``: one place, so that every one of them
uses the same model.

Today the folder is the one :mod:`tests.numeric.rotor_folder` writes (the
derived X, Y, K and H with hand-written kinematical equations).  Its labels
are those the tests use: parameters ``MB``, ``MR``, ``BETA(1..3)``,
``RHO(1..3)``; speeds ``U(1..7)``; outputs ``THETA``, ``KE``, ``HABS``
(conserved).
"""

from __future__ import annotations

from pathlib import Path


def paper_rotor_folder(where) -> Path:
    """Write the paper's rotor as a model folder in ``where``."""
    from tests.numeric.rotor_folder import write_rotor_folder

    return write_rotor_folder(Path(where))

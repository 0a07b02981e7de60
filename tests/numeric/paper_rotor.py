"""The paper's rotor spacecraft for the tests of batches and sweeps and for
``benchmarks/sweep.py``: one place, so that every one of them uses the same
model.

It is rotor_example's model: ``rotor_example/rotor.formac`` derived through
:mod:`formac.derivation` (the paper's program, with its loads F and T), with
the rotor's physics (:func:`rotor_example.params.physics`: positive masses,
the moments of rigid bodies) among the model's checks of its parameters.
Labels the tests use: parameters ``MB``, ``MR``, ``BETA(1..3)``,
``RHO(1..3)``; speeds ``U(1..7)``; outputs ``THETA``, ``KE`` and ``HABS``
(conserved).
"""

from __future__ import annotations


def paper_rotor(folder=None):
    """The paper's rotor derived into ``folder`` (default: the derivation
    cache): a :class:`formac.numeric.model.Model`."""
    from rotor_example.model import load_model

    return load_model(folder=folder).model

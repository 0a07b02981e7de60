"""The numeric layer: simulating the models that formac derives.

This subpackage is the only part of formac that imports numpy and scipy, and
it imports them only when a name that needs them is used: ``import
formac.numeric`` and :mod:`formac.numeric.files` stay numpy-free, so the
command line can write files atomically without loading numpy.

=========================  ================================================================
module                     its job
=========================  ================================================================
``files``                  the atomic writer of every file the project writes (numpy-free)
``status``                 the status table of a run (0 success ... -5 invariant drift)
``labels``                 model names: ``"BETA(1)"``, families ``BETA``, state layout
``validate``               the one validation pass over arguments (ValueError naming them)
``schedule``               parameters in time: tables (step, linear) and windows
``quaternion``             unit-quaternion blocks: product, exponential, normalisation
``solve``                  the solve of ``X*UDOT = Y``: Cholesky or LU, condition guard
``evaluator``              a model folder's ``model.py``, compiled for one state and batches
``compiled``               the C backend: ``model.c`` compiled by gcc, called through ctypes
``stability``              RK4 stability limit (Jacobian) and the per-step ``h rho`` guard
``integrators``            ``RK4``, ``LieRK4``, ``Midpoint`` and the ``METHODS`` table
``driver``                 the one driver: step loop, projection, sampling, statuses
``batch``                  many trajectories in lockstep: DOP853, RK45, RK4 per column
``result``                 :class:`Result`, fields named after the model's labels
``model``                  :class:`Model` and :func:`load_model`
``simulate``               a run split at breakpoints and switches, with its guards
``precision``              the work-precision engine
``tomlpos``                line and column of every key and value of a TOML document
``scene``                  TOML scenes: a checker that reports every error of a file
``sweep``                  Monte-Carlo sweeps: distributions, chunks, processes, Dask
=========================  ================================================================
"""

from __future__ import annotations

import importlib

__all__ = ["METHODS", "STATUS", "Model", "Result", "Schedule", "SweepResult", "load_model",
           "load_sweep", "write_atomic"]

_LAZY = {
    "METHODS": "formac.numeric.integrators",
    "STATUS": "formac.numeric.status",
    "Model": "formac.numeric.model",
    "Result": "formac.numeric.result",
    "Schedule": "formac.numeric.schedule",
    "SweepResult": "formac.numeric.sweep",
    "load_sweep": "formac.numeric.sweep",
    "load_model": "formac.numeric.model",
    "write_atomic": "formac.numeric.files",
}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'formac.numeric' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))

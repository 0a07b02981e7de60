"""The spacecraft's parameters: the paper's values and their validation.

``params`` is a dict keyed by the paper's names: ``MB``, ``MR`` (numbers) and
``BETA``, ``RHO``, ``B``, ``R``, ``F``, ``T`` (three numbers each).  Units are
SI: kg, kg m^2, m, N, N m.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PAPER_PARAMS", "SCALARS", "VECTORS", "validate_params"]

SCALARS = ("MB", "MR")
VECTORS = ("BETA", "RHO", "B", "R", "F", "T")

#: The simulation of the paper ("Simulation" section): F = T = 0.
PAPER_PARAMS = {
    "MB": 500.0,
    "MR": 10.0,
    "BETA": (110.0, 100.0, 90.0),
    "RHO": (50.0, 45.0, 10.0),
    "B": (3.0, 4.0, 5.0),
    "R": (-0.1, -0.2, -3.5),
    "F": (0.0, 0.0, 0.0),
    "T": (0.0, 0.0, 0.0),
}


def _finite(name: str, v) -> None:
    if not math.isfinite(v):
        raise ValueError(f"`{name}` must be finite, got {v!r}")


def _inertia(name: str, moments) -> None:
    a, b, c = moments
    if min(moments) < 0:
        raise ValueError(f"`{name}` must not be negative (principal moments), got {tuple(moments)}")
    # principal moments of a rigid body obey the triangle inequality
    for x, y, z in ((a, b, c), (b, c, a), (c, a, b)):
        if x > (y + z) * (1 + 1e-12):
            raise ValueError(
                f"`{name}` = {tuple(moments)} is not the inertia of a rigid body "
                "(each principal moment must not exceed the sum of the other two)")


def validate_params(params: dict, *, allow_extra: bool = False) -> dict:
    """Check ``params`` and return a clean copy (floats and 3-tuples).

    Raises ``ValueError`` naming the parameter for a missing key, a vector of
    the wrong length, a non-number, NaN or inf, a non-positive body mass,
    a negative rotor mass, or inertias that no rigid body has (``BETA``
    must be positive; ``RHO`` may be zero, a massless rotor, which the solve
    then reports as a singular X).
    """
    if not isinstance(params, dict):
        raise ValueError(f"`params` must be a dict, got {type(params).__name__}")
    out: dict = {}
    for name in SCALARS:
        if name not in params:
            raise ValueError(f"`{name}` is missing from params")
        try:
            v = float(params[name])
        except (TypeError, ValueError):
            raise ValueError(f"`{name}` must be a number, got {params[name]!r}") from None
        _finite(name, v)
        out[name] = v
    for name in VECTORS:
        if name not in params:
            raise ValueError(f"`{name}` is missing from params")
        try:
            arr = np.asarray(params[name], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"`{name}` must be three numbers, got {params[name]!r}") from None
        if arr.shape != (3,):
            raise ValueError(f"`{name}` must have 3 components, got shape {arr.shape}")
        for v in arr:
            _finite(name, float(v))
        out[name] = tuple(float(v) for v in arr)
    if out["MB"] <= 0:
        raise ValueError(f"`MB` (mass of the body) must be positive, got {out['MB']}")
    if out["MR"] < 0:
        raise ValueError(f"`MR` (mass of the rotor) must not be negative, got {out['MR']}")
    if min(out["BETA"]) <= 0:
        raise ValueError(f"`BETA` must be positive (principal moments), got {out['BETA']}")
    _inertia("BETA", out["BETA"])
    _inertia("RHO", out["RHO"])
    extra = set(params) - set(SCALARS) - set(VECTORS)
    if extra and not allow_extra:
        raise ValueError(f"unknown parameter(s) {', '.join(sorted(extra))}; "
                         f"allowed: {', '.join(SCALARS + VECTORS)}")
    return out

"""The spacecraft's parameters: the paper's values and the physics they must obey.

``params`` is a dict keyed by the paper's names: ``MB``, ``MR`` (numbers) and
``BETA``, ``RHO``, ``B``, ``R``, ``F``, ``T`` (three numbers each), the
families of ``rotor.formac``'s parameters.  Units are SI: kg, kg m^2, m, N,
N m.  The numbers themselves (finite, the right sizes) are checked by the
numeric layer's one validation pass (:mod:`formac.numeric.validate`);
:func:`physics` adds what no rigid body violates, and runs as a check of
the model (``Model.checks``) on every parameter set.
"""

from __future__ import annotations

from formac.numeric import validate

__all__ = ["PAPER_PARAMS", "SCALARS", "VECTORS", "physics", "validate_params"]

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


def physics(values: dict) -> None:
    """The rotor's physics of a parameter set ``{label: float}`` (``"MB"``,
    ``"BETA(1)"``): a positive body mass, a rotor mass not negative, the
    body's principal moments positive, and both bodies' moments those of a
    rigid body (each at most the sum of the other two).  ``RHO`` may be zero,
    a massless rotor, which the solve then reports as a singular X.  A
    ValueError names the parameter in backticks."""
    if "MB" in values and values["MB"] <= 0:
        raise ValueError(f"`MB` (mass of the body) must be positive, got {values['MB']}")
    if "MR" in values and values["MR"] < 0:
        raise ValueError(f"`MR` (mass of the rotor) must not be negative, got {values['MR']}")
    moments = {n: tuple(values[f"{n}({k})"] for k in (1, 2, 3)) for n in ("BETA", "RHO")
               if all(f"{n}({k})" in values for k in (1, 2, 3))}
    if "BETA" in moments and min(moments["BETA"]) <= 0:
        raise ValueError(f"`BETA` must be positive (principal moments), got {moments['BETA']}")
    for name, m in moments.items():
        _inertia(name, m)


def validate_params(params: dict, *, allow_extra: bool = False) -> dict:
    """Check a complete ``params`` dict and return a clean copy (floats and
    3-tuples).

    Raises ``ValueError`` naming the parameter for a missing key, a vector of
    the wrong length, a non-number, NaN or inf, an unknown name (unless
    ``allow_extra``), and whatever :func:`physics` refuses.
    """
    if not isinstance(params, dict):
        raise ValueError(f"`params` must be a dict, got {type(params).__name__}")
    out: dict = {}
    for name in SCALARS + VECTORS:
        if name not in params:
            raise ValueError(f"`{name}` is missing from params")
        if name in SCALARS:
            out[name] = validate.number(name, params[name])
        else:
            out[name] = tuple(validate.numbers(name, params[name], size=3).tolist())
    extra = set(params) - set(SCALARS) - set(VECTORS)
    if extra and not allow_extra:
        raise ValueError(f"unknown parameter(s) {', '.join(sorted(extra))}; "
                         f"allowed: {', '.join(SCALARS + VECTORS)}")
    physics(labels(out))
    return out


def labels(params: dict) -> dict:
    """``params`` keyed by label: ``{"MB": 500.0, "BETA(1)": 110.0, ...}``."""
    out = {}
    for name, v in params.items():
        if isinstance(v, tuple | list):
            out.update({f"{name}({k})": float(x) for k, x in enumerate(v, 1)})
        else:
            out[name] = float(v)
    return out

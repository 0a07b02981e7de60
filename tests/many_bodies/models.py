"""The generator's programs derived into model folders, and their numpy code
evaluated: shared by the tests of the many-body models."""

from __future__ import annotations

import io
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from formac.derivation import derive_model
from formac.lang.interp import run_script
from formac.ops.evaluate import evaluate
from rotor_example import kane


@dataclass
class Model:
    """A derived model: its metadata and its ``rhs`` and ``outputs``."""

    system: object
    meta: dict
    namespace: dict

    @property
    def labels(self) -> list[str]:
        return [label for label, _ in self.meta["parameters"]]

    @property
    def angles(self) -> list[int]:
        """The positions in the state of the rotor or joint angles Q(..)."""
        return [i for i, c in enumerate(self.meta["coordinates"]) if c.startswith("Q(")]

    def parameters(self, rng=None) -> dict:
        """The parameter table: the standard values, or (``rng`` given) each
        scaled by a random factor in [1/2, 3/2], the loads F and T drawn
        from a normal law, the unit axes AX and RF left as they are."""
        return random_table(dict(self.meta["parameters"]), rng)

    def state(self, rng) -> np.ndarray:
        """A random state: angles in [-3, 3], a unit quaternion, positions and
        speeds from a normal law."""
        coords = self.meta["coordinates"]
        y = rng.normal(size=len(coords) + len(self.meta["speeds"]))
        y[self.angles] = rng.uniform(-3, 3, size=len(self.angles))
        eps = [i for i, c in enumerate(coords) if c.startswith("EPS(")]
        if eps:
            y[eps] /= np.linalg.norm(y[eps])
        return y

    def split(self, y) -> tuple[np.ndarray, np.ndarray]:
        """The angles and the speeds of the state ``y``."""
        return y[self.angles], y[len(self.meta["coordinates"]):]

    def xy(self, y, table: dict):
        x, yy, _, _ = self.namespace["rhs"](0.0, y, [table[k] for k in self.labels])
        return x, yy

    def derivative(self, table: dict):
        """``f(t, y)`` of the state's differential equations (``X udot = Y``
        solved by Cholesky of ``-X``)."""
        p = [table[k] for k in self.labels]
        rhs = self.namespace["rhs"]

        def f(t, y):
            x, yy, rates, _ = rhs(t, y, p)
            c = np.linalg.cholesky(-x)
            udot = -np.linalg.solve(c.T, np.linalg.solve(c, yy))
            return np.concatenate([rates, udot])
        return f

    def outputs(self, y, table: dict) -> dict:
        values = self.namespace["outputs"](0.0, y, [table[k] for k in self.labels])
        return dict(zip(self.meta["outputs"], values, strict=True))


def derive(system, form: str, folder: Path, cosines: str = "atoms") -> Model:
    """Derive the program of ``system`` in ``form`` into ``folder`` (no cache)."""
    text = kane.program(system, form=form, cosines=cosines)
    out = derive_model(text, "kane_model.formac", folder=folder, use_cache=False)
    namespace: dict = {}
    exec((out / "model.py").read_text(), namespace)
    return Model(system, json.loads((out / "model.json").read_text()), namespace)


def random_table(table: dict, rng=None) -> dict:
    """The parameter table ``table`` (label -> standard value), or (``rng``
    given) each value scaled by a random factor in [1/2, 3/2], the loads F
    and T drawn from a normal law, the unit axes AX and RF left as they are."""
    table = dict(table)
    if rng is not None:
        for label, value in table.items():
            if label[:3] in ("F(1", "F(2", "F(3", "T(1", "T(2", "T(3"):
                table[label] = float(rng.normal())
            elif not label.startswith(("AX(", "RF(")):
                table[label] = value * float(rng.uniform(0.5, 1.5))
    return table


def spec_of(system, form: str = "explicit"):
    """The model of ``system``'s program, derived but not written out as code
    (a large explicit form's code takes minutes to write)."""
    text = kane.program(system, form=form)
    return run_script(text, "kane_model.formac", out=io.StringIO()).model_spec()


def spec_xy(spec, table: dict, y) -> tuple[np.ndarray, np.ndarray]:
    """``X`` and ``Y`` of a model at the state ``y`` (coordinates, then
    speeds) and the parameter table ``table`` (label -> value), its terms
    evaluated one by one in floats: the definitions first, in their order."""
    names = [q for q, _ in spec.coordinates] + list(spec.speeds)
    values = {x: float(v) for x, v in zip(names, y, strict=True)}
    values |= {p: float(table[label]) for p, label in
               ((p, str(p)) for p, _ in spec.parameters)}
    for name, value in spec.defines:
        values[name] = float(evaluate(value, values, exact=False))
    n = len(spec.speeds)
    x = np.array([[evaluate(spec.x[i, k], values, exact=False) for k in range(1, n + 1)]
                  for i in range(1, n + 1)], dtype=float)
    return x, np.array([evaluate(spec.y[i], values, exact=False) for i in range(1, n + 1)],
                       dtype=float)

"""The one result type of a simulation, with fields named after the model.

:class:`Result` is a dict with attribute access, like SciPy's ``OdeResult``:
``t``, ``y``, ``status``, ``message``, ``nfev``, ``success`` and the rest of
:data:`FIELDS`, plus one entry per coordinate, speed, integral and output of
the model under its label: ``res["Q"]``, ``res["U(4)"]``, ``res["KE"]``.
Identifiers are attributes too (``res.KE``), and so are families: ``res.U``
is the array of ``U(1)..U(7)`` (shape ``(7, m)``), ``res.H`` that of
``H(1)..H(3)``.
"""

from __future__ import annotations

import io
import json
import math

import numpy as np

from formac.numeric.labels import Names
from formac.numeric.status import STATUS

__all__ = ["FIELDS", "Result", "csv_text", "drift_series", "relative_drift"]

#: The fields every result has, beside the model's labels.
FIELDS = ("t", "y", "status", "message", "nfev", "success", "method", "seconds", "cond",
          "drift", "segments", "stability", "nfev_checks", "labels")


class Result(dict):
    """A simulation's trajectory (one column per time) and its checks.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Output times.
    y : ndarray, shape (n, m)
        The states (coordinates, speeds, the integrals asked for).
    status, message : int, str
        :data:`formac.numeric.status.STATUS`; ``success`` is ``status == 0``.
    nfev : int
        Right-hand sides of the integration (``nfev_checks``: of the
        stability checks).
    method : str
    seconds : float
        Wall time of the integration.
    cond : ndarray
        Condition numbers of X at up to 11 sampled output times (at every
        time when the output ``"cond"`` is asked for).
    drift : dict
        Conserved output -> largest relative change from its value at t = 0.
    segments : list of (float, float)
        The intervals integrated one by one (split at breakpoints and switches).
    stability : list
        The :class:`formac.numeric.stability.Stability` checks of a fixed-step run.
    labels : tuple of str
        The model's labels in this result, in order.
    """

    def __getattr__(self, name: str):
        try:
            return self[name]
        except KeyError:
            pass
        value = self.family(name)
        if value is None:
            raise AttributeError(f"the result has no field or label {name!r}; its labels: "
                                 f"{Names(self.get('labels', ())).describe()}") from None
        return value

    def __dir__(self):
        names = Names(self.get("labels", ()))
        return sorted(set(super().__dir__()) | {k for k in self if k.isidentifier()}
                      | set(names.families))

    def family(self, base: str):
        """The members of a family stacked in subscript order (shape ``dims +
        (m,)``), or None if ``base`` names no complete family."""
        names = Names(self.get("labels", ()))
        dims = names.shape(base)
        if dims is None:
            return None
        rows = [self[names.labels[i]] for _, i in names.families[base]]
        return np.array(rows).reshape(dims + np.shape(self["t"]))

    @property
    def status_name(self) -> str:
        return STATUS.get(self["status"], "unknown")

    def __repr__(self) -> str:
        n = np.size(self.get("t", ()))
        return (f"Result(status={self.get('status')} ({self.status_name}), {n} times, "
                f"labels {Names(self.get('labels', ())).describe()})")

    # -- files ----------------------------------------------------------------------------
    def selected(self, labels=None) -> list:
        """``labels`` (labels or family base names) as labels; all by default."""
        if labels is None:
            return list(self["labels"])
        names = Names(self["labels"])
        out = []
        for name in labels:
            pos = names.positions(name)
            if pos is None:
                raise ValueError(f"`labels`: the result has no {name!r}; it has "
                                 f"{names.describe()}")
            out += [names.labels[i] for i in pos]
        return out

    def to_json(self, labels=None) -> dict:
        """``{"t": [...], label: [...], "status": .., "message": ..}``, JSON-able
        (non-finite numbers become null)."""
        out = {"t": _floats(self["t"])}
        for label in self.selected(labels):
            out[label] = _floats(self[label])
        out["status"] = int(self["status"])
        out["message"] = str(self["message"])
        return out

    def json_text(self, labels=None) -> str:
        return json.dumps(self.to_json(labels), indent=1) + "\n"

    def csv_text(self, labels=None) -> str:
        """A header ``t,<labels>`` and one row per time (``repr`` of the floats)."""
        cols = self.selected(labels)
        return csv_text(["t", *cols], [np.asarray(self["t"])] + [np.asarray(self[c])
                                                                 for c in cols])


def csv_text(headers, columns, fmt=repr) -> str:
    """A header line and one row per entry of the ``columns`` (of equal
    lengths), each number written by ``fmt``."""
    buf = io.StringIO()
    buf.write(",".join(headers) + "\n")
    for row in zip(*columns, strict=True):
        buf.write(",".join(fmt(float(v)) for v in row) + "\n")
    return buf.getvalue()


def drift_series(v) -> np.ndarray:
    """The change of ``v`` from ``v[0]`` at each time, relative to ``v[0]``
    (absolute when ``v[0]`` is 0)."""
    v = np.asarray(v, dtype=float)
    return np.abs(v / v[0] - 1) if v[0] else np.abs(v - v[0])


def relative_drift(v) -> float:
    """The largest of :func:`drift_series`."""
    return float(np.max(drift_series(v)))


def _floats(a) -> list:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(a, dtype=float).ravel()]

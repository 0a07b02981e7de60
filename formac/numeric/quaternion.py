"""Unit-quaternion blocks of a state: product, exponential, normalisation.

A model declares four of its coordinates a unit quaternion
``eps = (e1, e2, e3, e4)`` (scalar part last, the paper's Euler parameters)
whose rates are ``eps' = 1/2 eps (x) (w, 0)`` (Eqs. 27-30).  A *block* is the
4-tuple of the positions of ``e1..e4`` in the state.  This module is the one
place where a block is normalised.
"""

from __future__ import annotations

import math

import numpy as np

from formac.numeric.validate import shown

__all__ = ["Blocks", "quat_exp", "quat_mul", "rate_omega"]


def quat_mul(a, b):
    """Quaternion product ``a (x) b`` of 4-sequences (vector part first, scalar last)."""
    a1, a2, a3, a4 = a
    b1, b2, b3, b4 = b
    return (
        a4 * b1 + b4 * a1 + a2 * b3 - a3 * b2,
        a4 * b2 + b4 * a2 + a3 * b1 - a1 * b3,
        a4 * b3 + b4 * a3 + a1 * b2 - a2 * b1,
        a4 * b4 - a1 * b1 - a2 * b2 - a3 * b3,
    )


def quat_exp(v1, v2, v3):
    """``exp((v, 0))`` of a pure quaternion: ``(sin|v| v/|v|, cos|v|)``, a unit quaternion."""
    a2 = v1 * v1 + v2 * v2 + v3 * v3
    a = math.sqrt(a2)
    if not math.isfinite(a):
        return (math.nan,) * 4
    s = math.sin(a) / a if a > 1e-4 else 1.0 - a2 / 6.0 + a2 * a2 / 120.0
    return (s * v1, s * v2, s * v3, math.cos(a))


def rate_omega(eps, deps):
    """The angular velocity ``w`` of ``eps' = 1/2 eps (x) (w, 0)``:
    ``(w, 0) = 2 conj(eps) (x) eps' / |eps|^2``."""
    e1, e2, e3, e4 = eps
    w = quat_mul((-e1, -e2, -e3, e4), deps)
    c = 2.0 / (e1 * e1 + e2 * e2 + e3 * e3 + e4 * e4)
    return [c * w[0], c * w[1], c * w[2]]


class Blocks:
    """The quaternion blocks of a state layout.

    Parameters
    ----------
    blocks : sequence of 4-sequences of int
        Positions of ``e1, e2, e3, e4`` of each block.
    size : int, optional
        The state's size, to check the positions against.
    """

    def __init__(self, blocks=(), size: int | None = None) -> None:
        out = []
        for b in blocks:
            try:
                idx = tuple(int(i) for i in b)
            except (TypeError, ValueError):
                raise ValueError("`quaternions`: a block is four state positions, got "
                                 f"{shown(b)}") from None
            if len(idx) != 4 or any(isinstance(i, bool) or i != int(i) for i in b) or \
                    len(set(idx)) != 4:
                raise ValueError(f"`quaternions`: a block is four distinct state positions, "
                                 f"got {shown(b)}")
            if size is not None and not all(0 <= i < size for i in idx):
                raise ValueError(f"`quaternions`: the block {idx} leaves the state of size "
                                 f"{size}")
            out.append(idx)
        used = [i for b in out for i in b]
        if len(set(used)) != len(used):
            raise ValueError("`quaternions`: two blocks share a state position")
        self.blocks = tuple(out)
        # contiguous blocks are sliced, others indexed
        self._index = [slice(b[0], b[0] + 4) if b == tuple(range(b[0], b[0] + 4)) else list(b)
                       for b in self.blocks]

    def __bool__(self) -> bool:
        return bool(self.blocks)

    def __iter__(self):
        return iter(self.blocks)

    def __len__(self) -> int:
        return len(self.blocks)

    def normalize(self, y, copy: bool = True) -> np.ndarray:
        """``y`` (shape ``(n,)`` or ``(n, m)``) with every block at unit norm."""
        y = np.array(y, dtype=float) if copy else y
        for ix in self._index:
            if y.ndim == 1:  # one state (after every step): Python floats are quicker
                a, b, c, d = y[ix].tolist()
                y[ix] *= 1.0 / math.sqrt(a * a + b * b + c * c + d * d)
            else:
                y[ix] /= np.sqrt(np.sum(y[ix] ** 2, axis=0))
        return y

    def norm_error(self, y) -> float:
        """``max | |eps| - 1 |`` over the blocks and the columns of ``y``."""
        y = np.asarray(y, dtype=float)
        worst = 0.0
        for ix in self._index:
            n = np.sqrt(np.sum(y[ix] ** 2, axis=0))
            worst = max(worst, float(np.max(np.abs(n - 1.0))) if n.size else 0.0)
        return worst

"""Model folders written by hand, in the format the derivation writes.

Each system has a closed form or a conservation law the tests check
independently of the numeric layer:

``oscillator``
    ``M Q'' = -K Q``: ``X = -M``, ``Y = K Q`` (Kane's ``F + F* = 0`` with
    ``F* = -M U'``, ``F = -K Q``), energy ``E = M U^2/2 + K Q^2/2``.
``rigid_body``
    The torque-free rigid body: body rates ``W(1..3)`` (``X = -diag(I)``,
    ``Y = w x I w`` component-wise), Euler parameters ``E(1..4)`` with the
    paper's Eqs. 27-30 as rates, a quaternion block; outputs the energy, ``|H|``,
    the N-frame components of H and ``|eps|``.
``singular``
    ``X = -diag(1, 1 - Q(1))``, ``Y = (-1, 0)``: ``Q(1) = t^2/2`` reaches 1 at
    ``t = sqrt(2)``, where X becomes singular (``spd`` chooses the solve).
``pair``
    Two masses on a line, the second riding on the first (``X = -[[M1+M2, M2],
    [M2, M2]]``), a spring on the first, the second speed lockable.
``pushed``
    A mass pushed by a force parameter ``F`` (scheduled in the tests), with the
    integral ``W`` of its power ``F U`` and the output ``KE``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

OSCILLATOR = '''\
import numpy as np


def rhs(t, y, p):
    Q, U = y[0], y[1]
    M, K = p[0], p[1]
    X = np.array([[-M]])
    Y = np.array([K * Q])
    return X, Y, [U], ()


def outputs(t, y, p):
    Q, U = y[0], y[1]
    M, K = p[0], p[1]
    return (M * U**2 / 2 + K * Q**2 / 2, np.arctan2(-U * np.sqrt(M / K), Q))
'''

RIGID_BODY = '''\
import numpy as np


def rhs(t, y, p):
    e1, e2, e3, e4, w1, w2, w3 = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    i1, i2, i3 = p[0], p[1], p[2]
    X = np.array([[-i1, 0.0, 0.0], [0.0, -i2, 0.0], [0.0, 0.0, -i3]])
    Y = np.array([(i3 - i2) * w2 * w3, (i1 - i3) * w3 * w1, (i2 - i1) * w1 * w2])
    rates = [0.5 * (w1 * e4 - w2 * e3 + w3 * e2), 0.5 * (w1 * e3 + w2 * e4 - w3 * e1),
             0.5 * (-w1 * e2 + w2 * e1 + w3 * e4), 0.5 * (-w1 * e1 - w2 * e2 - w3 * e3)]
    return X, Y, rates, ()


def outputs(t, y, p):
    e1, e2, e3, e4, w1, w2, w3 = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    i1, i2, i3 = p[0], p[1], p[2]
    h1, h2, h3 = i1 * w1, i2 * w2, i3 * w3
    c11, c12, c13 = 1 - 2 * e2 * e2 - 2 * e3 * e3, 2 * (e1 * e2 - e3 * e4), 2 * (e3 * e1 + e2 * e4)
    c21, c22, c23 = 2 * (e1 * e2 + e3 * e4), 1 - 2 * e3 * e3 - 2 * e1 * e1, 2 * (e2 * e3 - e1 * e4)
    c31, c32, c33 = 2 * (e3 * e1 - e2 * e4), 2 * (e2 * e3 + e1 * e4), 1 - 2 * e1 * e1 - 2 * e2 * e2
    return ((h1 * w1 + h2 * w2 + h3 * w3) / 2, np.sqrt(h1 * h1 + h2 * h2 + h3 * h3),
            c11 * h1 + c12 * h2 + c13 * h3, c21 * h1 + c22 * h2 + c23 * h3,
            c31 * h1 + c32 * h2 + c33 * h3, np.sqrt(e1 * e1 + e2 * e2 + e3 * e3 + e4 * e4))
'''

SINGULAR = '''\
import numpy as np


def rhs(t, y, p):
    q1, q2, u1, u2 = y[0], y[1], y[2], y[3]
    X = np.array([[-1.0, 0.0], [0.0, -(1.0 - q1)]])
    Y = np.array([-1.0, 0.0])
    return X, Y, [u1, u2], ()


def outputs(t, y, p):
    return (y[0],)
'''

PAIR = '''\
import numpy as np


def rhs(t, y, p):
    q1, q2, u1, u2 = y[0], y[1], y[2], y[3]
    m1, m2, k = p[0], p[1], p[2]
    X = np.array([[-(m1 + m2), -m2], [-m2, -m2]])
    Y = np.array([k * q1, 0.0 * q2])
    return X, Y, [u1, u2], ()


def outputs(t, y, p):
    q1, q2, u1, u2 = y[0], y[1], y[2], y[3]
    m1, m2, k = p[0], p[1], p[2]
    return (m1 * u1**2 / 2 + m2 * (u1 + u2)**2 / 2 + k * q1**2 / 2,)
'''

PUSHED = '''\
import numpy as np


def rhs(t, y, p):
    Q, U = y[0], y[1]
    M, F = p[0], p[1]
    return np.array([[-M]]), np.array([-F]), [U], [F * U]


def outputs(t, y, p):
    return (p[0] * y[1]**2 / 2,)
'''

SYSTEMS = {
    "oscillator": (OSCILLATOR, {
        "coordinates": ["Q"], "speeds": ["U"], "parameters": [["M", 2.0], ["K", 8.0]],
        "initial": {"Q": 1.0}, "outputs": ["E", "PHASE"], "conserved": ["E"], "spd": True,
        "t_end": 10.0}),
    "rigid_body": (RIGID_BODY, {
        "coordinates": ["E(1)", "E(2)", "E(3)", "E(4)"], "speeds": ["W(1)", "W(2)", "W(3)"],
        "parameters": [["I(1)", 2.0], ["I(2)", 1.0], ["I(3)", 2.0 / 3.0]],
        "initial": {"E(4)": 1.0, "W(1)": math.cos(1.1), "W(3)": math.sin(1.1)},
        "outputs": ["KE", "HABS", "HN(1)", "HN(2)", "HN(3)", "NORM"],
        "conserved": ["KE", "HABS", "HN(1)", "HN(2)", "HN(3)"],
        "quaternions": [["E(1)", "E(2)", "E(3)", "E(4)"]], "spd": True, "t_end": 100.0}),
    "singular": (SINGULAR, {
        "coordinates": ["Q(1)", "Q(2)"], "speeds": ["U(1)", "U(2)"], "parameters": [],
        "outputs": ["Q1"], "spd": True, "t_end": 3.0}),
    "pair": (PAIR, {
        "coordinates": ["Q(1)", "Q(2)"], "speeds": ["U(1)", "U(2)"],
        "parameters": [["M1", 3.0], ["M2", 1.0], ["K", 16.0]], "initial": {"Q(1)": 0.5},
        "outputs": ["E"], "conserved": ["E"], "spd": True}),
    "pushed": (PUSHED, {
        "coordinates": ["Q"], "speeds": ["U"], "integrals": ["W"],
        "parameters": [["M", 2.0], ["F", 0.0]], "initial": {"U": 1.0}, "outputs": ["KE"],
        "spd": True}),
}


def write(folder, system: str, **changes) -> Path:
    """Write the model folder of ``system`` (metadata ``changes`` applied)."""
    source, meta = SYSTEMS[system]
    meta = {"name": system, "source": f"{system}.formac", **meta, **changes}
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "model.json").write_text(json.dumps(meta, indent=1) + "\n")
    (folder / "model.py").write_text(changes.pop("source_text", source))
    return folder

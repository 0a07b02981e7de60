"""A model folder of the paper's rotor spacecraft, made from today's derivation.

The X, Y, K and H(1..3) terms are those rotor_example derives from
``rotor.formac`` (Appendix B); the kinematical equations are added here by
hand, as formac terms: ``Q' = U(4)``, the Euler-parameter rates (Eqs. 27-30)
and the position rates (Eqs. 31-33, with the direction cosines of Eqs.
34-42), and the output ``THETA = ACOS(C11)`` (Eq. 43).  numpy source for them
comes from formac's own printer, with every leaf bound to its place in ``y``
or ``p``, as the derivation's ``model.py`` binds them (``CQ`` and ``SQ`` are
computed first and passed in, so that the printer's shared subexpressions
can contain them).

State: ``Q, E(1..4), XP(1..3)`` (coordinates), then ``U(1..7)`` (speeds).

For a batch, the entries of X, Y and H are packed as the derivation's
``model.py`` packs them, each assigned into one array of the batch's shape
(``_PACK``), not through ``np.broadcast_arrays``, which costs three times as
much on the 49 entries of X.
"""

from __future__ import annotations

import json
from pathlib import Path

import formac
from formac.printing import numpy_code

COORDINATES = ["Q", "E(1)", "E(2)", "E(3)", "E(4)", "XP(1)", "XP(2)", "XP(3)"]
SPEEDS = [f"U({j})" for j in range(1, 8)]
PARAMETERS = [("MB", 500.0), ("MR", 10.0), ("BETA(1)", 110.0), ("BETA(2)", 100.0),
              ("BETA(3)", 90.0), ("RHO(1)", 50.0), ("RHO(2)", 45.0), ("RHO(3)", 10.0),
              ("B(1)", 3.0), ("B(2)", 4.0), ("B(3)", 5.0), ("R(1)", -0.1), ("R(2)", -0.2),
              ("R(3)", -3.5), ("F(1)", 0.0), ("F(2)", 0.0), ("F(3)", 0.0), ("T(1)", 0.0),
              ("T(2)", 0.0), ("T(3)", 0.0)]
OUTPUTS = ["KE", "H(1)", "H(2)", "H(3)", "THETA", "HABS"]

_C = {  # the direction cosines C(i,j) = n_i . b_j of Eqs. 34-42
    (1, 1): "1-2*E(2)**2-2*E(3)**2", (1, 2): "2*(E(1)*E(2)-E(3)*E(4))",
    (1, 3): "2*(E(3)*E(1)+E(2)*E(4))", (2, 1): "2*(E(1)*E(2)+E(3)*E(4))",
    (2, 2): "1-2*E(3)**2-2*E(1)**2", (2, 3): "2*(E(2)*E(3)-E(1)*E(4))",
    (3, 1): "2*(E(3)*E(1)-E(2)*E(4))", (3, 2): "2*(E(2)*E(3)+E(1)*E(4))",
    (3, 3): "1-2*E(1)**2-2*E(2)**2",
}
RATES = [
    "U(4)",
    "1/2*(U(1)*E(4)-U(2)*E(3)+U(3)*E(2))",  # Eq. 27
    "1/2*(U(1)*E(3)+U(2)*E(4)-U(3)*E(1))",  # Eq. 28
    "1/2*(-U(1)*E(2)+U(2)*E(1)+U(3)*E(4))",  # Eq. 29
    "1/2*(-U(1)*E(1)-U(2)*E(2)-U(3)*E(3))",  # Eq. 30
    *(f"U(5)*({_C[i, 1]})+U(6)*({_C[i, 2]})+U(7)*({_C[i, 3]})" for i in (1, 2, 3)),  # 31-33
]


def _bindings() -> dict:
    """Every leaf -> its element of ``y`` or ``p`` (1-based, as printed)."""
    out = {}
    for i, label in enumerate(COORDINATES + SPEEDS):
        out[label] = f"y({i + 1})"
    for k, (label, _) in enumerate(PARAMETERS):
        out[label] = f"p({k + 1})"
    return out


_PACK = """
def _pack(dims, values):
    \"\"\"The entries of an output array: floats for one state, else each entry
    assigned into one array of the batch's shape.\"\"\"
    try:
        a = np.array(values, dtype=float)
    except ValueError:
        batch = next(np.shape(v) for v in values if np.ndim(v))
        a = np.empty((len(values), *batch))
        for i, v in enumerate(values):
            a[i] = v
    return a.reshape(dims + a.shape[1:])
"""


def _source(terms: dict) -> str:
    parse = formac.parse
    xy = [(k, v) for k, v in terms.items() if k.split("(")[0] in ("X", "Y")]
    rates = [(f"RATE{i + 1}", parse(r)) for i, r in enumerate(RATES)]
    inv = [(k, v) for k, v in terms.items() if k.split("(")[0] in ("KE", "H")]
    extra = [("THETA", parse(f"ACOS({_C[1, 1]})")),
             ("HABS", parse("SQRT(H(1)**2+H(2)**2+H(3)**2)"))]
    over = _bindings()
    rhs = numpy_code.function_source(xy + rates, "rotor_rhs", cse=True, overrides=over)
    outs = numpy_code.function_source(inv + extra, "rotor_outputs", cse=True, overrides=over)
    return "\n".join([rhs, outs, _PACK, '''
def rhs(t, y, p):
    X, Y, *rates = rotor_rhs(CQ=np.cos(y[0]), SQ=np.sin(y[0]), p=p, y=y)
    return X, Y, rates, ()


def outputs(t, y, p):
    KE, H, THETA, HABS = rotor_outputs(CQ=np.cos(y[0]), SQ=np.sin(y[0]), p=p, y=y)
    return KE, H[0], H[1], H[2], THETA, HABS
'''])


def write_rotor_folder(folder, rotor_model=None) -> Path:
    """Write the folder; ``rotor_model``: a ``rotor_example`` model whose
    derived terms to use (default: ``rotor_example.load_model()``)."""
    if rotor_model is None:
        from rotor_example import load_model

        rotor_model = load_model()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    meta = {"name": "rotor", "source": "rotor.formac", "coordinates": COORDINATES,
            "speeds": SPEEDS, "integrals": [], "parameters": [list(p) for p in PARAMETERS],
            "initial": {"U(4)": 1.0, "E(4)": 1.0}, "outputs": OUTPUTS,
            "conserved": ["KE", "HABS"], "quaternions": [["E(1)", "E(2)", "E(3)", "E(4)"]],
            "locked": [], "spd": True, "time": "T", "t_end": 100.0}
    (folder / "model.json").write_text(json.dumps(meta, indent=1) + "\n")
    (folder / "model.py").write_text(_source(rotor_model.outputs()))
    return folder

"""The layers point one way (every import statement of every module, lazy ones too).

* only ``formac/numeric`` imports numpy or scipy;
* ``formac/core`` imports nothing of formac beyond itself (and the errors);
* ``formac/ops`` sits on the core only;
* ``formac/printing`` takes terms: it imports nothing from ``formac.lang``,
  the numeric layer, the derivation or the command line;
* ``formac/lang`` and ``formac/derivation.py`` know nothing of the numeric
  layer but its numpy-free atomic writer;
* ``rotor_example`` is a client: no integrator or solver of its own
  (nothing of ``scipy.integrate`` or ``scipy.linalg``), and no private
  module of formac's numeric layer but those it is meant to build on;
* ``import formac`` loads neither numpy nor scipy.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def imports(path: Path) -> list[tuple[int, str]]:
    """``(line, module)`` of every import in the file (``from a.b import c``
    gives ``a.b`` and ``a.b.c``)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.append((node.lineno, node.module))
            out += [(node.lineno, f"{node.module}.{a.name}") for a in node.names]
    return out


def modules(where: str) -> list[Path]:
    path = REPO / where
    return [path] if path.is_file() else sorted(path.rglob("*.py"))


def under(module: str, prefixes) -> bool:
    """``module`` is one of ``prefixes`` or inside one (``"name="``: that module only)."""
    return any(module == p.rstrip("=") or (not p.endswith("=") and module.startswith(p + "."))
               for p in prefixes)


#: (files, what they must not import, what is allowed inside that anyway)
RULES = [
    # (the core's pickling hook imports the package itself, which installs the parser)
    ("formac/core", ("formac", "numpy", "scipy"), ("formac.core", "formac.errors", "formac=")),
    ("formac/ops", ("formac", "numpy", "scipy"), ("formac.core", "formac.ops", "formac.errors")),
    ("formac/printing", ("formac.lang", "formac.numeric", "formac.derivation", "formac.cli",
                         "numpy", "scipy"), ()),
    ("formac/lang", ("formac.numeric", "formac.derivation", "formac.cli", "numpy", "scipy"),
     ()),
    ("formac/derivation.py", ("formac.numeric", "formac.cli", "numpy", "scipy"),
     ("formac.numeric.files",)),
    ("formac/cli.py", ("numpy", "scipy"), ()),
    ("formac/testing.py", ("numpy", "scipy"), ()),
    ("formac/__init__.py", ("numpy", "scipy"), ()),
    ("rotor_example", ("scipy.integrate", "scipy.linalg", "formac.numeric.driver",
                       "formac.numeric.integrators", "formac.numeric.solve"), ()),
]


@pytest.mark.parametrize(("where", "forbidden", "allowed"), RULES, ids=[r[0] for r in RULES])
def test_imports_point_one_way(where, forbidden, allowed):
    bad = []
    for path in modules(where):
        for line, module in imports(path):
            if under(module, forbidden) and not under(module, allowed):
                bad.append(f"{path.relative_to(REPO)}:{line}: imports {module}")
    assert not bad, "\n".join(bad)


def test_only_the_numeric_layer_imports_numpy():
    bad = [f"{p.relative_to(REPO)}:{line}: {m}" for p in modules("formac")
           if "numeric" not in p.relative_to(REPO).parts
           for line, m in imports(p) if under(m, ("numpy", "scipy"))]
    assert not bad, "\n".join(bad)


def test_import_formac_loads_no_numpy():
    code = ("import sys, formac, formac.cli, formac.derivation, formac.numeric\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'scipy')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=REPO, check=True, timeout=120).stdout
    assert out.strip() == "[]"

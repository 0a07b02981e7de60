"""What a simulation shows: the report on the terminal, and its files.

:func:`report` prints the run's status, method, right-hand sides and time;
each conserved output at t = 0 with its largest drift; each integral's value
at the end; the drift of each quaternion's norm; and a short table of the
outputs (every tenth of the run).  :func:`write_json`, :func:`write_csv` and
:func:`write_plot` write the result (atomically: a failure never leaves a
half-written file in place of a good one).

The numbers are in the units of the script.  A client that knows them (the
rotor's are SI) describes its model with a :class:`Presentation`: display
names, units, the columns of the table and of the plot.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from formac.numeric.files import write_atomic
from formac.numeric.quaternion import Blocks
from formac.numeric.result import csv_text, drift_series
from formac.numeric.status import STATUS

__all__ = ["PLOT_FORMATS", "PLOT_SUFFIXES", "Column", "Presentation", "check_plot_path",
           "csv_text", "report", "write_csv", "write_json", "write_plot"]


@dataclass(frozen=True)
class Column:
    """A column of the table or a panel of the plot: an output ``label``
    shown as ``header``, multiplied by ``scale`` (radians to degrees, say)."""

    label: str
    header: str
    scale: float = 1.0


@dataclass(frozen=True)
class Presentation:
    """How the report and the plot name a model's quantities.

    ``names`` and ``units`` map labels to what the report calls them
    (``"KE"`` -> ``"K"``, ``"N-m"``); ``table`` and ``plot`` are the columns
    shown (default: every output); ``table_step(t_end)`` the spacing of the
    table's rows (default a tenth of the run); ``drift`` the outputs whose
    start and drift are reported (default the conserved ones); ``units_note``
    says where the units come from.  ``balance`` is ``(energy, works)``: the
    label of the kinetic energy and those of the integrals that are the work
    of driving effects; when any of those works is not 0, the energy's
    drift line gives way to the work-energy balance (the change of the energy
    against the work done, both along the run).
    """

    names: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    time: str = "t"
    table: tuple | None = None
    plot: tuple | None = None
    title: str = ""
    table_step: object = None
    drift: tuple | None = None
    units_note: str = "units: those of the script"
    balance: tuple | None = None

    def name(self, label: str) -> str:
        return self.names.get(label, label)

    def unit(self, label: str) -> str:
        return self.units.get(label, "")

    def columns(self, which: str, res, outputs) -> list[Column]:
        """The columns of the ``"table"`` or the ``"plot"`` that ``res`` has."""
        chosen = self.table if which == "table" else self.plot
        if chosen is None:
            chosen = [Column(label, self.name(label)) for label in outputs]
        return [c for c in chosen if c.label in res]


GENERAL = Presentation()


def report(res, model, presentation: Presentation | None = None, out=None) -> None:
    """Print the report of ``res`` (a :class:`~formac.numeric.result.Result`
    of ``model``) to ``out`` (default standard output)."""
    pr = presentation or GENERAL
    lines = []
    status = int(res["status"])
    lines.append(f"status {status} ({STATUS.get(status, 'unknown')}): {res['message']}")
    lines.append(f"method {res['method']}: {res['nfev']} right-hand sides, "
                 f"{res['seconds']:.3f} s")
    if pr.units_note:
        lines.append(pr.units_note)
    t = np.asarray(res["t"])
    if t.size:
        energy, works = pr.balance or (None, ())
        works = [w for w in works if w in res and np.any(np.asarray(res[w]) != 0)]
        for label in model.conserved if pr.drift is None else pr.drift:
            if label in res and not (label == energy and works):
                lines.append(_drift_line(pr, label, np.asarray(res[label])))
            elif label not in res and label in res.get("drift", {}):  # not asked for
                lines.append(f"{pr.name(label)}: largest drift {res['drift'][label]:.2e} "
                             "relative")
        if works and energy in res:
            lines.append(_balance_line(pr, energy, works, res))
        for label in model.integrals:
            if label in res:
                unit = pr.unit(label)
                lines.append(f"{pr.names.get(label, label + ' at the end')}: "
                             f"{float(res[label][-1]):.6g}" + (f" {unit}" if unit else ""))
        blocks = Blocks(model.quaternions)
        for block in blocks:
            labels = [model.state_labels[i] for i in block]
            lines.append(f"quaternion {', '.join(labels)}: largest | |eps| - 1 | = "
                         f"{Blocks([block]).norm_error(res['y']):.2e}")
        lines += _table(res, pr, model.outputs)
    print("\n".join(lines), file=out)


def _drift_line(pr: Presentation, label: str, v: np.ndarray) -> str:
    v0 = float(v[0])
    d = float(np.max(np.abs(v - v0)))
    rel = f"{float(np.max(drift_series(v))):.2e} relative" if v0 else "absolute: it starts at 0"
    unit = f"{pr.unit(label):9s}" if pr.unit(label) else " "
    return f"{pr.name(label)}(0) = {v0:.4f} {unit}largest drift {d:.3e} ({rel})"


def _balance_line(pr: Presentation, energy: str, works, res) -> str:
    """The work-energy balance: ``E(t) - E(0)`` against the work ``W(t)`` done
    by the driving effects, both along the run; its largest mismatch."""
    e = np.asarray(res[energy], dtype=float)
    w = np.sum([np.asarray(res[label], dtype=float) for label in works], axis=0)
    change = e - e[0]
    miss = float(np.max(np.abs(change - w)))
    scale = float(np.max(np.abs(change)))
    rel = f", {miss / scale:.2e} of the largest change" if scale else ""
    unit = f" {pr.unit(energy)}" if pr.unit(energy) else ""
    name = pr.name(energy)
    return (f"work-energy balance: {name}(0) = {e[0]:.4f}{unit}, {name}(end) - {name}(0) = "
            f"{change[-1]:.6g}{unit}, work done = {w[-1]:.6g}{unit} "
            f"({' + '.join(pr.name(label) for label in works)}); largest "
            f"|{name}(t) - {name}(0) - work(t)| = {miss:.3e}{rel}")


def _table(res, pr: Presentation, outputs) -> list[str]:
    cols = pr.columns("table", res, outputs)
    t = np.asarray(res["t"])
    if not cols:
        return []
    step = pr.table_step(t[-1]) if pr.table_step else t[-1] / 10
    rows = sorted({int(np.argmin(np.abs(t - tt))) for tt in np.arange(0.0, t[-1] + 1e-9, step)}
                  if step > 0 else {0})
    widths = [max(12, len(c.header) + 2) for c in cols]
    head = f"{pr.time:>8}" + "".join(f"{c.header:>{w}}" for c, w in zip(cols, widths,
                                                                          strict=True))
    out = [head]
    for i in rows:
        cells = "".join(f"{c.scale * float(res[c.label][i]):{w}.4f}" if
                        abs(c.scale * float(res[c.label][i])) < 1e6 else
                        f"{c.scale * float(res[c.label][i]):{w}.4g}"
                        for c, w in zip(cols, widths, strict=True))
        out.append(f"{float(t[i]):8.1f}{cells}")
    return out


# -- files --------------------------------------------------------------------------------
def write_json(res, path) -> None:
    """``t``, every label of the result, ``status`` and ``message``."""
    write_atomic(path, res.json_text())


def write_csv(res, path) -> None:
    """The same columns as the JSON, one row per output time."""
    write_atomic(path, res.csv_text())


#: The image formats of a plot, by the file name's suffix: those that matplotlib
#: writes byte for byte the same on every run (its PDF and SVG carry a date or
#: random ids).
PLOT_SUFFIXES = (".png", ".jpg", ".jpeg")
PLOT_FORMATS = "PNG or JPEG, by the file name's suffix"


def check_plot_path(path, suffixes=PLOT_SUFFIXES) -> str:
    """The image format of the plot file ``path`` (``"png"`` or ``"jpeg"``),
    from its suffix; a suffix not in ``suffixes`` is a ValueError (before any
    run)."""
    suffix = Path(path).suffix.lower()
    if suffix not in suffixes:
        kinds = " or ".join(dict.fromkeys("JPEG" if s in (".jpg", ".jpeg") else s[1:].upper()
                                          for s in suffixes))
        raise ValueError(f"--plot {path}: the plot is a {kinds} image; give a file name "
                         f"ending in {' or '.join(suffixes)}")
    return "jpeg" if suffix == ".jpg" else suffix[1:]


def write_plot(res, path, outputs, presentation: Presentation | None = None) -> None:
    """The ``outputs`` (labels) against t, one panel each, in the format of the
    file name's suffix (:data:`PLOT_SUFFIXES`; needs matplotlib)."""
    image = check_plot_path(path)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError("--plot needs matplotlib: python -m pip install -e '.[plot]'") \
            from None
    pr = presentation or GENERAL
    cols = pr.columns("plot", res, outputs)
    if not cols:
        raise ValueError("--plot: the model has no outputs to plot")
    t = np.asarray(res["t"])
    fig, axes = plt.subplots(len(cols), 1, figsize=(7, 1.2 + 2.3 * len(cols)), dpi=120,
                             sharex=True, squeeze=False)
    for ax, c in zip(axes[:, 0], cols, strict=True):
        ax.plot(t, c.scale * np.asarray(res[c.label], dtype=float), lw=1.2, color="k")
        ax.set_ylabel(c.header)
        ax.grid(alpha=0.3)
        if math.isfinite(t[-1]) and t[-1] > t[0]:
            ax.set_xlim(t[0], t[-1])
    axes[-1, 0].set_xlabel(pr.time)
    if pr.title:
        axes[0, 0].set_title(pr.title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format=image, metadata={"Software": None} if image == "png" else None)
    plt.close(fig)
    write_atomic(path, buf.getvalue())

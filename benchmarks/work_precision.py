"""Work-precision of the integrators: what accuracy costs in time.

The same engine as ``python -m rotor_example accuracy``
(:mod:`rotor_example.accuracy`), with its outputs written next to the other
benchmark results:

* a table per problem and the quickest method per error level on stdout;
* ``benchmarks/results/work_precision.json`` (every point: error, final
  error, median wall time, RHS calls, drift of K, H and |eps|; the machine);
* ``benchmarks/results/work_precision_rotor.png``, ``..._rigid.png`` (error vs
  wall time and vs RHS calls, log-log, one line per method) and
  ``..._long_drift.png`` (drift of K and H vs time over 10^4 s).

Problems: the paper's rotor spacecraft over 100 s (error in theta against
DOP853 at rtol 1e-13); the torque-free body I = (2, 1, 2/3) over 100 s
(error in w against the Jacobi-elliptic closed form); the paper's case over
10^4 s (drift only).  Methods: RK45, DOP853, LSODA, Radau, BDF, fixed-step
RK4, the Lie-group LieRK4 and (rigid body) the implicit midpoint.

The default run takes about 3-4 minutes on two loaded cores (3 repeats, and
a point whose run takes more than 2 s is not repeated; the 10^4 s problem
runs one setting per method, without Radau and BDF).  Options:

* ``--quick``: a check in seconds (three methods, two settings each, 20 s runs, a 100 s
  long run, one repeat; :data:`rotor_example.accuracy.QUICK`; about 5 s);
* ``--long``: the long problem's full ladder (three settings per method,
  Radau and BDF included; adds 5-10 minutes);
* ``--repeats N --max-repeat-seconds S``: more repeats for steadier times
  (the full run: ``--repeats 7 --max-repeat-seconds 30 --long``);
* ``--problems rotor,rigid,long`` and ``--methods ...`` to select.

Run: ``python benchmarks/work_precision.py [options]``.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rotor_example.accuracy import accuracy_main

RESULTS = Path(__file__).resolve().parent / "results"


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--json" not in argv:
        argv += ["--json", str(RESULTS / "work_precision.json")]
    if "--plot" not in argv:
        argv += ["--plot", str(RESULTS)]
    return accuracy_main(argv)


if __name__ == "__main__":
    sys.exit(main())

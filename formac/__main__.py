"""``python -m formac``: the command line (see :mod:`formac.cli`)."""

from formac.cli import main

raise SystemExit(main())

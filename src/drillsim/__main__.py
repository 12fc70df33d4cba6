"""``python -m drillsim``: the command line interface (:mod:`drillsim.cli`)."""

from .cli import main

raise SystemExit(main())

"""``python -m drillsim``: the command line interface (:mod:`drillsim.cli`)."""

from drillsim.cli import main

raise SystemExit(main())

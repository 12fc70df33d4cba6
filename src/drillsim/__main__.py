"""``python -m drillsim``: the command line interface (:mod:`drillsim.cli`)."""

from drillsim.cli import main

if __name__ == "__main__":
    raise SystemExit(main())

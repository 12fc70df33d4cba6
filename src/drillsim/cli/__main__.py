"""``python -m drillsim.cli``: the same as ``python -m drillsim`` (:func:`drillsim.cli.main`)."""

from drillsim.cli import main

if __name__ == "__main__":
    raise SystemExit(main())

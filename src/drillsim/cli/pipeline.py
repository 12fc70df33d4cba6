"""``drillsim pipeline``: Snakemake, after checking its config files and saying its cost."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from drillsim.cli.arguments import print_error
from drillsim.config import ConfigError, load_config

_CONFIRM_CORE_HOURS = 2.0  # drillsim.pipeline.estimate.CONFIRM_CORE_HOURS

#: The one line ``drillsim pipeline`` prints (exit status 1) where Snakemake is not installed:
#: it is the ``workflow`` extra, not a dependency of the library (pyproject.toml).
NEEDS_SNAKEMAKE = "the pipeline needs Snakemake: pip install 'drillsim[workflow]'"


def configure(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``drillsim pipeline`` (for ``--help``: everything is snakemake's)."""
    parser.add_argument(
        "snakemake_args",
        nargs=argparse.REMAINDER,
        metavar="ARGS",
        help="arguments of snakemake, e.g. --cores 2 all --configfile config/tiny.yaml; "
        "--estimate prints the jobs, core-hours and wall time of the study and exits; "
        "--yes skips the confirmation asked above 2 core-hours from a terminal",
    )


def configfile_arguments(args: Sequence[str]) -> list[str]:
    """The paths given to snakemake's ``--configfile``/``--configfiles`` (any form)."""
    paths, taking = [], False
    for token in args:
        if token in ("--configfile", "--configfiles"):
            taking = True
            continue
        if token.startswith(("--configfile=", "--configfiles=")):
            paths.append(token.split("=", 1)[1])
            taking = False
            continue
        if token.startswith("-"):
            taking = False
            continue
        if taking:
            paths.append(token)
    return paths


def check_configfiles(args: Sequence[str]) -> None:
    """Each ``--configfile`` is a readable YAML mapping (ConfigError naming the file)."""
    if "--configfile" in args or "--configfiles" in args:
        if not configfile_arguments(args):
            raise ConfigError("--configfile: expected one or more config files")
    for path in configfile_arguments(args):
        try:
            load_config(path)
        except ConfigError as exc:
            raise ConfigError(f"--configfile: {exc}") from None


def _pipeline_estimate(snakemake_args: Sequence[str]):
    """The cost of the study these snakemake arguments run (config/config.yaml overlaid by
    their --configfile files, --cores cores)."""
    import os
    from pathlib import Path

    from drillsim.config import validate_config
    from drillsim.pipeline.estimate import estimate

    files = [p for p in [Path("config/config.yaml")] if p.is_file()]
    files += [Path(p) for p in configfile_arguments(snakemake_args)]
    config = validate_config(load_config(*files)) if files else validate_config({})
    cores = 1
    for k, arg in enumerate(snakemake_args):
        value = None
        if arg in ("--cores", "-c", "--jobs", "-j") and k + 1 < len(snakemake_args):
            value = snakemake_args[k + 1]
        elif arg.startswith(("--cores=", "--jobs=")):
            value = arg.split("=", 1)[1]
        if value is not None:
            cores = os.cpu_count() or 1 if value == "all" else int(value)
    return estimate(config, cores)


def run(args: argparse.Namespace) -> int:
    """``snakemake ARGS`` after checking the config files it is given.

    Snakemake reads ``--configfile`` before the Snakefile runs and reports a missing
    file with a traceback; this checks the files first (one line, exit 2) and then
    replaces itself with ``python -m snakemake ARGS`` (same interpreter and environment).
    Without Snakemake in that environment it prints :data:`NEEDS_SNAKEMAKE` (exit 1).
    """
    import importlib.util
    import os

    snakemake_args = list(args.snakemake_args)
    only_estimate = "--estimate" in snakemake_args
    confirmed = "--yes" in snakemake_args
    snakemake_args = [a for a in snakemake_args if a not in ("--estimate", "--yes")]
    check_configfiles(snakemake_args)
    cost = _pipeline_estimate(snakemake_args)
    if only_estimate:
        print(cost.line())
        return 0
    if importlib.util.find_spec("snakemake") is None:
        return print_error(NEEDS_SNAKEMAKE, 1)
    print(f"drillsim: {cost.line()}", file=sys.stderr)
    dry = bool({"-n", "--dry-run", "--dryrun"} & set(snakemake_args))
    if cost.core_hours > _CONFIRM_CORE_HOURS and not (confirmed or dry) and sys.stdin.isatty():
        answer = input(f"drillsim: about {cost.core_hours:.2g} core-hours: go on? [y/N] ")
        if answer.strip().lower() not in ("y", "yes"):
            return print_error("not started (answer y, or pass --yes)", 1)
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(sys.executable, [sys.executable, "-m", "snakemake", *snakemake_args])
    return 0  # not reached

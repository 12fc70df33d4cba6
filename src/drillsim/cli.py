"""Command line interface: ``drillsim <command> CONFIG ...``.

Commands (each one function, registered in :data:`COMMANDS`)::

    drillsim modes CONFIG [--count N] [--json]   lowest natural frequencies (Hz) and kinds
    drillsim static CONFIG --out FILE.nc         static state under gravity with wall contact
    drillsim model CONFIG --out FILE.nc          FE model, reduced basis and static state
    drillsim simulate CONFIG --V0 V --Omega W [--tf S] [--model MODEL.nc] [--out FILE.nc] [--json]
                                                 one run at (V0, Ω), nominal bit-rock law
    drillsim cell CONFIG --model MODEL.nc --V0 25m/h --Omega 50rpm [--block K | --realizations A:B] --out FILE.nc
                                                 one grid cell, nominal or realisations
    drillsim pipeline SNAKEMAKE_ARGS...          snakemake, after checking its --configfile files
                                                 (needs the workflow extra: drillsim[workflow])

CONFIG is a YAML file; its ``model:`` section is read by
:meth:`drillsim.config.ModelParameters.from_dict` (missing keys take the defaults). A bad
configuration or argument value prints one line ``drillsim: error: <message>`` on stderr
and exits with status 2, writing nothing; a failed computation (for example a static solve
that does not converge) or an unwritable output exits with status 1. Output files are
written atomically (:func:`drillsim.io.files.write_dataset_atomic`).

To add a command, write ``configure(parser)`` (adds its arguments) and ``run(args) -> int``
(does the work, raises ConfigError/ValueError for bad input) and add one entry to
:data:`COMMANDS`, for example ``"simulate": Command("run one grid cell", _configure_simulate,
_run_simulate)``.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from drillsim import KERNEL_CACHE_DIR, __version__
from drillsim.config import ConfigError, ModelParameters, SimulationSettings, load_config


@dataclass(frozen=True)
class Command:
    """A subcommand: its help line, its argument set-up and the function that runs it."""

    help: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


class _ArgumentParser(argparse.ArgumentParser):
    """argparse whose usage errors are one line ``drillsim: error: ...`` with status 2."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(2, f"drillsim: error: {message} (see '{self.prog} --help')\n")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {value}")
    return value


def _add_config_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "config",
        metavar="CONFIG",
        help="YAML configuration file (the sections the command uses: model:, and for "
        "simulate and cell simulation:; every section is checked, an unknown key is an error)",
    )


def _add_out_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out",
        required=True,
        metavar="FILE.nc",
        help="output NetCDF file (written atomically; parent directories are created)",
    )


def read_model_parameters(path: str) -> ModelParameters:
    """The model parameters of a YAML config file (raises ConfigError naming the key)."""
    return ModelParameters.from_dict(load_config(path).get("model"), prefix="model")


# ------------------------------------------------------------------------------ modes


def _configure_modes(parser: argparse.ArgumentParser) -> None:
    _add_config_argument(parser)
    parser.add_argument(
        "--count",
        type=_positive_int,
        metavar="N",
        help="number of modes (default: the reduced basis of the config, "
        "model.reduced_basis.n_modes or every mode below cutoff_hz)",
    )
    parser.add_argument(
        "--json",
        action="store_true",
        help='print a JSON list of {"frequency_hz": ..., "kind": ...}',
    )


def _run_modes(args: argparse.Namespace) -> int:
    from drillsim.fe.assembly import build_finite_element_model
    from drillsim.fe.reduction import mode_kind, natural_modes

    parameters = read_model_parameters(args.config)
    fe = build_finite_element_model(parameters)
    available = fe.free_dofs.size - 2  # the sparse eigensolver's limit
    if args.count is not None:
        if args.count > available:
            raise ValueError(
                f"--count: at most {available} modes for {parameters.n_elements} "
                f"elements, got {args.count}"
            )
        omega2, shapes = natural_modes(fe, args.count)
    else:
        settings = parameters.reduced_basis
        omega2, shapes = natural_modes(fe, min(settings.n_modes, available), settings.cutoff_hz)
    frequencies = (np.sqrt(np.clip(omega2, 0.0, None)) / (2.0 * np.pi)).tolist()
    kinds = [mode_kind(fe, shapes[:, j]) for j in range(shapes.shape[1])]
    if args.json:
        print(
            json.dumps(
                [{"frequency_hz": f, "kind": k} for f, k in zip(frequencies, kinds)], indent=1
            )
        )
        return 0
    print(
        f"# {len(frequencies)} lowest natural modes, {args.config} "
        f"({parameters.n_elements} elements, {fe.free_dofs.size} free DOFs)"
    )
    print(f"{'mode':>4}  {'frequency_hz':>14}  kind")
    for index, (f, k) in enumerate(zip(frequencies, kinds), start=1):
        print(f"{index:>4}  {f:>14.6g}  {k}")
    return 0


# ------------------------------------------------------------------------------ static


def _configure_static(parser: argparse.ArgumentParser) -> None:
    _add_config_argument(parser)
    _add_out_argument(parser)


def _run_static(args: argparse.Namespace) -> int:
    from drillsim.io.atomic import write_dataset_atomic
    from drillsim.io.files import static_state_dataset
    from drillsim.model.build import build_model

    model = build_model(read_model_parameters(args.config))
    dataset = static_state_dataset(model)
    write_dataset_atomic(dataset, args.out)
    in_contact = dataset["contact_force"].values < 0.0
    print(
        f"wrote {args.out}: {int(in_contact.sum())} of {in_contact.size} nodes on the wall, "
        f"{model.static.iterations} Newton iterations"
    )
    return 0


# ------------------------------------------------------------------------------ model


def _configure_model(parser: argparse.ArgumentParser) -> None:
    _add_config_argument(parser)
    _add_out_argument(parser)


def _run_model(args: argparse.Namespace) -> int:
    from drillsim.dynamics.simulate import warm_up
    from drillsim.io.files import save_model
    from drillsim.model.build import build_model

    model = build_model(read_model_parameters(args.config))
    save_model(model, args.out)
    # Compile the integrator into the kernel cache once, before the simulation jobs.
    compile_time = warm_up()
    print(f"integrator kernels ready in {compile_time:.1f} s (cache: {KERNEL_CACHE_DIR or 'none'})")
    basis = model.basis
    print(
        f"wrote {args.out}: {basis.size} basis vectors "
        f"({basis.frequencies_hz.min():.4g}-{basis.frequencies_hz.max():.4g} Hz), "
        f"{model.fe.n_dofs} DOFs, static state in {model.static.iterations} Newton iterations"
    )
    return 0


# ------------------------------------------------------------------------------ simulate


def _configure_simulate(parser: argparse.ArgumentParser) -> None:
    _add_config_argument(parser)
    parser.add_argument(
        "--V0",
        required=True,
        metavar="V",
        help="imposed axial speed: m/s, or with a unit (35m/h, 0.0097m/s)",
    )
    parser.add_argument(
        "--Omega",
        required=True,
        metavar="W",
        help="imposed rotation speed: rad/s, or with a unit (60rpm, 6.28rad/s)",
    )
    parser.add_argument(
        "--tf",
        metavar="S",
        help="end of the simulation and of the analysis window, s (default: simulation.t_final)",
    )
    parser.add_argument(
        "--t-start",
        metavar="S",
        help="start of the analysis window, s (default: simulation.t_start)",
    )
    parser.add_argument(
        "--model",
        metavar="MODEL.nc",
        help="saved model (drillsim model) to reuse instead of building one",
    )
    parser.add_argument(
        "--out",
        metavar="FILE.nc",
        help="write the results (scalars and decimated time series) here, atomically",
    )
    parser.add_argument("--json", action="store_true", help="print the scalar observables as JSON")


def read_simulation_settings(
    path: str, t_final: str | None = None, t_start: str | None = None
) -> SimulationSettings:
    """The ``simulation:`` section of a config, with optional ``--tf``, ``--t-start``."""
    section = dict(load_config(path).get("simulation") or {})
    for flag, key, text, positive in (
        ("--tf", "t_final", t_final, True),
        ("--t-start", "t_start", t_start, False),
    ):
        if text is None:
            continue
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"{flag}: must be a number of seconds, got {text!r}") from None
        if not np.isfinite(value) or value < 0 or (positive and value == 0):
            bound = "> 0" if positive else ">= 0"
            raise ValueError(f"{flag}: must be a finite number {bound}, got {text!r}")
        section[key] = value
    settings = SimulationSettings.from_dict(section, prefix="simulation")
    return settings


def _run_simulate(args: argparse.Namespace) -> int:
    from drillsim.dynamics.simulate import simulate
    from drillsim.io.atomic import write_dataset_atomic
    from drillsim.io.files import load_model
    from drillsim.io.provenance import provenance_attrs
    from drillsim.model.build import build_model
    from drillsim.units import KN, M_PER_H, MPA, RPM, parse_speed

    drive_velocity = parse_speed(args.V0, "V0")
    drive_speed = parse_speed(args.Omega, "Omega")
    _hint_bare_numbers(args.V0, args.Omega)
    from drillsim.config import validate_config

    validate_config(load_config(args.config))  # every section: an unknown key is an error
    try:
        settings = read_simulation_settings(args.config, args.tf, args.t_start)
    except ConfigError as error:
        if "t_start" in str(error) and args.tf is not None:
            raise ConfigError(f"{error} (set --t-start with --tf)") from None
        raise
    parameters = read_model_parameters(args.config)
    _check_model_file(args.model)
    _warn_far_speeds(drive_velocity, drive_speed)
    if args.model:
        model = load_model(args.model)
        if model.parameters != parameters:
            raise ValueError(
                f"--model: {args.model} was built from other model parameters "
                f"than the model: section of {args.config}"
            )
    else:
        model = build_model(parameters)
    result = simulate(model, drive_velocity, drive_speed, settings)
    scalars = {
        "V0_m_per_s": drive_velocity,
        "Omega_rad_per_s": drive_speed,
        "status": int(result.status[0]),
        "failure_reason": result.failure_reason[0],
        "rop_m_per_s": float(result.rop[0]),
        "rop_m_per_h": float(result.rop[0] / M_PER_H),
        "efficiency": float(result.efficiency[0]),
        "max_von_mises_pa": float(result.max_von_mises[0]),
        "max_von_mises_x_m": float(result.max_von_mises_position[0]),
        "max_von_mises_t_s": float(result.max_von_mises_time[0]),
        "off_rock_fraction": float(result.off_rock_fraction[0]),
        "energy_residual_relative": float(result.relative_energy_residual[0]),
        "n_impacts": float(result.n_impacts[0]),
        "max_contact_force_n": float(result.max_contact_force[0]),
        "max_line_load_n_per_m": float(result.max_line_load[0]),
        "max_wall_force_n": float(result.max_wall_force[0]),
        "mean_wall_force_n": float(result.mean_wall_force[0]),
        "t_start_s": result.t_start,
        "t_final_s": result.t_final,
        "t_reached_s": float(result.t_reached[0]),
        "n_steps": int(result.step_counts["n_steps"][0]),
        "min_step_s": float(result.min_step[0]),
        "max_step_s": float(result.max_step[0]),
        "rejected_steps": {
            k: int(v[0]) for k, v in result.step_counts.items() if k.startswith("rejected")
        },
        "wall_time_s": result.wall_time,
    }
    if args.out:
        write_dataset_atomic(result.to_dataset(provenance_attrs(model.parameters)), args.out)
    if args.json:
        print(json.dumps(scalars, indent=1))
    else:
        print(
            f"V0 = {drive_velocity / M_PER_H:.4g} m/h, Omega = {drive_speed / RPM:.4g} rpm, "
            f"window [{result.t_start:g}, {result.t_final:g}] s, "
            f"{'ok' if scalars['status'] == 0 else 'FAILED: ' + scalars['failure_reason']}"
        )
        print(
            f"  rate of penetration  {scalars['rop_m_per_h']:.4f} m/h ({scalars['rop_m_per_s']:.6g} m/s)"
        )
        print(f"  efficiency           {scalars['efficiency']:.4f}")
        print(
            f"  max von Mises stress {scalars['max_von_mises_pa'] / MPA:.3f} MPa at "
            f"x = {scalars['max_von_mises_x_m']:.2f} m, t = {scalars['max_von_mises_t_s']:.4f} s"
        )
        print(f"  bit off the rock     {100 * scalars['off_rock_fraction']:.2f} % of the window")
        print(
            f"  energy audit         residual {scalars['energy_residual_relative']:.2e} of the input work"
        )
        print(
            f"  wall impacts         {scalars['n_impacts']:.0f}; largest line load "
            f"{scalars['max_line_load_n_per_m'] / KN:.2f} kN/m (one node: "
            f"{scalars['max_contact_force_n'] / KN:.1f} kN); total wall force mean "
            f"{scalars['mean_wall_force_n'] / KN:.1f} kN, largest "
            f"{scalars['max_wall_force_n'] / KN:.1f} kN"
        )
        rejected = ", ".join(
            f"{k.removeprefix('rejected_')} {v}" for k, v in scalars["rejected_steps"].items()
        )
        print(
            f"  time steps           {scalars['n_steps']} accepted "
            f"({scalars['min_step_s']:.2g}-{scalars['max_step_s']:.2g} s), rejected: {rejected}"
        )
        print(
            f"  wall time            {result.wall_time:.1f} s"
            + (f"; wrote {args.out}" if args.out else "")
        )
    return 0 if scalars["status"] == 0 else 1


# ------------------------------------------------------------------------------ cell


def _configure_cell(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "config",
        metavar="CONFIG",
        help="YAML configuration file (its simulation:, uncertainty: and "
        "monte_carlo: sections are used); /dev/stdin to pipe it in",
    )
    parser.add_argument(
        "--model", required=True, metavar="MODEL.nc", help="model file written by 'drillsim model'"
    )
    parser.add_argument(
        "--V0",
        required=True,
        metavar="SPEED",
        help="imposed axial velocity, e.g. 25m/h (a bare number is m/s)",
    )
    parser.add_argument(
        "--Omega",
        required=True,
        metavar="SPEED",
        help="imposed rotation speed, e.g. 50rpm (a bare number is rad/s)",
    )
    which = parser.add_mutually_exclusive_group()
    which.add_argument(
        "--block",
        type=int,
        metavar="K",
        help="run block K of realisations (monte_carlo.block_size of CONFIG)",
    )
    which.add_argument(
        "--realizations",
        metavar="START:STOP",
        help="run realisations START .. STOP-1; default (and without --block): "
        "the nominal bit-rock parameters",
    )
    _add_out_argument(parser)
    parser.add_argument("--progress", action="store_true", help="progress bar on stderr")
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        metavar="N",
        help="realisations integrated at once (default 1; the numbers do not depend on it)",
    )


def _run_cell(args: argparse.Namespace) -> int:
    from drillsim.units import parse_speed
    from drillsim.uq.montecarlo import cell_command

    _warn_far_speeds(parse_speed(args.V0, "V0"), parse_speed(args.Omega, "Omega"))
    _check_model_file(args.model)

    print(
        cell_command(
            args.config,
            args.model,
            args.V0,
            args.Omega,
            out=args.out,
            block=args.block,
            realizations=args.realizations,
            progress=args.progress,
            threads=args.threads,
        )
    )
    return 0


# ------------------------------------------------------------------------------ pipeline


_CONFIRM_CORE_HOURS = 2.0  # drillsim.pipeline.estimate.CONFIRM_CORE_HOURS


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


def _configure_pipeline(parser: argparse.ArgumentParser) -> None:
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


#: The one line ``drillsim pipeline`` prints (exit status 1) where Snakemake is not installed:
#: it is the ``workflow`` extra, not a dependency of the library (pyproject.toml).
NEEDS_SNAKEMAKE = "the pipeline needs Snakemake: pip install 'drillsim[workflow]'"


def _run_pipeline(args: argparse.Namespace) -> int:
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
        return _error(NEEDS_SNAKEMAKE, 1)
    print(f"drillsim: {cost.line()}", file=sys.stderr)
    dry = bool({"-n", "--dry-run", "--dryrun"} & set(snakemake_args))
    if cost.core_hours > _CONFIRM_CORE_HOURS and not (confirmed or dry) and sys.stdin.isatty():
        answer = input(f"drillsim: about {cost.core_hours:.2g} core-hours: go on? [y/N] ")
        if answer.strip().lower() not in ("y", "yes"):
            return _error("not started (answer y, or pass --yes)", 1)
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(sys.executable, [sys.executable, "-m", "snakemake", *snakemake_args])
    return 0  # not reached


# ------------------------------------------------------------------------------ entry point

#: Registered subcommands, by name, in the order ``drillsim --help`` lists them.
COMMANDS: dict[str, Command] = {
    "modes": Command(
        "print the lowest natural frequencies (Hz) of the constrained linear model",
        _configure_modes,
        _run_modes,
    ),
    "static": Command(
        "write the static state under gravity with wall contact (NetCDF)",
        _configure_static,
        _run_static,
    ),
    "model": Command(
        "build and save the FE model, reduced basis and static state (NetCDF)",
        _configure_model,
        _run_model,
    ),
    "cell": Command(
        "simulate one grid cell (V0, Omega), nominal or a block of realisations (NetCDF)",
        _configure_cell,
        _run_cell,
    ),
    "simulate": Command(
        "simulate one operating point (V0, Omega) and print rop, efficiency, max von Mises stress",
        _configure_simulate,
        _run_simulate,
    ),
    "pipeline": Command(
        "run the Snakemake pipeline (snakemake ARGS) after checking its --configfile files",
        _configure_pipeline,
        _run_pipeline,
    ),
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one subparser per registered command."""
    parser = _ArgumentParser(
        prog="drillsim",
        description="Nonlinear stochastic dynamics of horizontal drillstrings "
        "(Cunha Jr, Soize & Sampaio 2015).",
    )
    parser.add_argument("--version", action="version", version=f"drillsim {__version__}")
    subparsers = parser.add_subparsers(
        dest="command", metavar="COMMAND", required=True, parser_class=_ArgumentParser
    )
    for name, cmd in COMMANDS.items():
        sub = subparsers.add_parser(name, help=cmd.help, description=cmd.help)
        cmd.configure(sub)
        sub.set_defaults(run=cmd.run)
    return parser


def _error(message: str, status: int) -> int:
    first_line = str(message).strip().splitlines()[0] if str(message).strip() else "unknown error"
    print(f"drillsim: error: {first_line}", file=sys.stderr)
    return status


#: Options whose value may start with a minus sign (a negative speed is refused by the
#: value check with its own message, not by argparse as "expected one argument").
VALUE_OPTIONS = ("--V0", "--Omega", "--tf")
_NEGATIVE_VALUE = re.compile(r"^-\.?\d")


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--Omega -5rpm`` as ``--Omega=-5rpm`` (argparse would take ``-5rpm`` for an option).

    >>> join_negative_values(["simulate", "c.yaml", "--Omega", "-5rpm", "--V0", "20m/h"])
    ['simulate', 'c.yaml', '--Omega=-5rpm', '--V0', '20m/h']
    """
    out, tokens = [], list(argv)
    index = 0
    while index < len(tokens):
        token = tokens[index]
        if (
            token in VALUE_OPTIONS
            and index + 1 < len(tokens)
            and _NEGATIVE_VALUE.match(tokens[index + 1])
        ):
            out.append(f"{token}={tokens[index + 1]}")
            index += 2
            continue
        out.append(token)
        index += 1
    return out


def _check_model_file(path: str | None) -> None:
    """A missing ``--model`` file is bad input (exit 2), not a failed computation."""
    from pathlib import Path

    if path is not None and not Path(path).is_file():
        raise ValueError(f"--model: no such file: {path}")


def _hint_bare_numbers(V0: str, Omega: str) -> None:
    """A bare number is SI (m/s, rad/s): say so when it reads like m/h or rpm."""
    for option, text, unit, si, display in (
        ("--V0", V0, "m/h", "m/s", 1.0),
        ("--Omega", Omega, "rpm", "rad/s", 1.0),
    ):
        try:
            value = float(text)
        except ValueError:
            continue  # has a unit
        if value * display >= 1.0 and option == "--V0" or value >= 30.0 and option == "--Omega":
            print(
                f"drillsim: warning: {option} {text}: a bare number is {si}; "
                f"did you mean {text}{unit}?",
                file=sys.stderr,
            )


def _warn_far_speeds(V0: float, Omega: float) -> None:
    """One warning line per speed far outside drilling practice (drillsim.pipeline)."""
    from drillsim.pipeline.checks import speed_warning
    from drillsim.units import M_PER_H, RPM

    for line in speed_warning(V0 / M_PER_H, Omega / RPM, ("--V0", "--Omega")):
        print(f"drillsim: warning: {line}", file=sys.stderr)


class _Stopped(BaseException):
    """SIGTERM received (a job manager, `scancel`): unwinds like KeyboardInterrupt."""


def _raise_stopped(signum, frame):
    raise _Stopped()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 failure, 2 bad input,
    130 interrupted by SIGINT, 143 stopped by SIGTERM).

    SIGINT and SIGTERM unwind the command (an output being written is removed, see
    :func:`drillsim.io.files.write_dataset_atomic`) and print one line instead of a traceback.
    """
    import signal
    import threading

    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["pipeline"] and not set(argv[1:2]) & {"-h", "--help"}:
        # Everything after `pipeline` is snakemake's (argparse would read its options).
        args = argparse.Namespace(snakemake_args=argv[1:], run=_run_pipeline)
    else:
        args = build_parser().parse_args(join_negative_values(argv))
    from drillsim.model.static import StaticSolveError

    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _raise_stopped)
    try:
        return args.run(args)
    except (ConfigError, ValueError) as exc:
        return _error(str(exc), 2)
    except (StaticSolveError, OSError) as exc:
        return _error(str(exc), 1)
    except KeyboardInterrupt:
        return _error("interrupted (SIGINT), nothing written", 128 + signal.SIGINT)
    except _Stopped:
        return _error("stopped (SIGTERM), nothing written", 128 + signal.SIGTERM)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    raise SystemExit(main())

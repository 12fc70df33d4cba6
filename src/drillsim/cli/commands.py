"""The model commands: ``drillsim modes``, ``drillsim static`` and ``drillsim model``."""

from __future__ import annotations

import argparse
import json

import numpy as np

from drillsim import KERNEL_CACHE_DIR
from drillsim.cli.arguments import (
    add_config_argument,
    add_out_argument,
    positive_int,
    read_model_parameters,
)

# ------------------------------------------------------------------------------ modes


def configure_modes(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``drillsim modes``."""
    add_config_argument(parser)
    parser.add_argument(
        "--count",
        type=positive_int,
        metavar="N",
        help="number of modes (default: the reduced basis of the config, "
        "model.reduced_basis.n_modes or every mode below cutoff_hz)",
    )
    parser.add_argument(
        "--json",
        action="store_true",
        help='print a JSON list of {"frequency_hz": ..., "kind": ...}',
    )


def run_modes(args: argparse.Namespace) -> int:
    """Print the lowest natural frequencies (Hz) and kinds of the constrained linear model."""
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


def configure_static(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``drillsim static``."""
    add_config_argument(parser)
    add_out_argument(parser)


def run_static(args: argparse.Namespace) -> int:
    """Write the static state under gravity with wall contact."""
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


def configure_model(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``drillsim model``."""
    add_config_argument(parser)
    add_out_argument(parser)


def run_model(args: argparse.Namespace) -> int:
    """Build and save the FE model, reduced basis and static state; compile the kernels."""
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

"""NetCDF datasets of drillsim: the saved model, the static state, the simulation results.

The model file holds what is expensive or solver-dependent: the reduced basis Φ with its
ω² and mode kinds, and the static state (Q0 and the wall contact force). The finite
element matrices are not stored: :func:`load_model` rebuilds them from the stored
parameters with :func:`drillsim.fe.assembly.build_finite_element_model`, which is cheap and
deterministic. Layout of a model file::

    dims       x (n_nodes), dof (n_dofs = 6 n_nodes), basis (n_basis)
    x(x)                       node position, m
    dof_node(dof), dof_field(dof)   node index and field name (u, v, w, theta_x, ...) of a DOF
    basis_vectors(dof, basis)  Φ, M-normalised, kg^-1/2 (rotation rows rad kg^-1/2 m^-1)
    omega_squared(basis)       diag(ΦᵀKΦ), rad² s⁻²
    frequency_hz(basis)        √ω² / 2π, Hz
    kind(basis)                axial | torsional | bending | static-correction
    static_displacement(dof)   Q0, m (rotation rows rad)
    static_contact_force(x)    normal wall force F_n, N (≤ 0)
    global attrs               model_parameters (JSON), config_fingerprint (sha256),
                               drillsim_version, static_newton_iterations,
                               static_relative_residual, Conventions = "CF-1.8"

Every write goes through :func:`drillsim.io.atomic.write_dataset_atomic`: a crashed or
interrupted job leaves either the old file or none, never a truncated one.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from drillsim import __version__
from drillsim.config import ModelParameters
from drillsim.fe.assembly import build_finite_element_model
from drillsim.fe.element import DOFS_PER_NODE, FIELD_NAMES, V, W
from drillsim.fe.reduction import ReducedBasis
from drillsim.io.atomic import write_dataset_atomic
from drillsim.io.provenance import canonical_json, config_fingerprint, provenance_attrs
from drillsim.model.build import DrillstringModel
from drillsim.model.static import StaticState
from drillsim.quantities import SCALARS

#: Kind of file written by :func:`save_model`, checked by :func:`load_model`.
MODEL_FILE_KIND = "drillsim-model"


def _kinds_array(kinds) -> np.ndarray:
    return np.array(list(kinds), dtype=object)


def model_dataset(model: DrillstringModel) -> xr.Dataset:
    """The saved form of a model (see the module docstring for the layout)."""
    fe, basis, static = model.fe, model.basis, model.static
    n_nodes = fe.n_nodes
    dof_node = np.repeat(np.arange(n_nodes), DOFS_PER_NODE)
    dof_field = np.array(list(FIELD_NAMES) * n_nodes, dtype=object)
    dataset = xr.Dataset(
        data_vars={
            "basis_vectors": (
                ("dof", "basis"),
                basis.vectors,
                {
                    "long_name": "reduced basis Phi (M-normalised mode shapes and static corrections)",
                    "units": "kg-1/2",
                    "comment": "rows of the rotation DOFs (dof_field theta_*) are in rad kg-1/2 m-1; "
                    "the modal coordinates q of Q = Phi q are in kg1/2 m",
                },
            ),
            "omega_squared": (
                ("basis",),
                basis.omega_squared,
                {
                    "long_name": "diagonal of Phi^T K Phi (squared natural circular frequency)",
                    "units": "rad2 s-2",
                },
            ),
            "frequency_hz": (
                ("basis",),
                basis.frequencies_hz,
                {
                    "long_name": "natural frequency sqrt(omega_squared) / (2 pi)",
                    "units": "Hz",
                },
            ),
            "kind": (
                ("basis",),
                _kinds_array(basis.kinds),
                {
                    "long_name": "dominant field of each basis vector",
                    "units": "1",
                    "flag_meanings": "axial torsional bending static-correction",
                },
            ),
            "static_displacement": (
                ("dof",),
                static.displacement,
                {
                    "long_name": "static equilibrium displacement Q0 under gravity and wall contact",
                    "units": "m",
                    "comment": "rows of the rotation DOFs (dof_field theta_*) are in rad",
                },
            ),
            "static_contact_force": (
                ("x",),
                static.contact_force,
                {
                    "long_name": "normal wall contact force F_n at static equilibrium (<= 0)",
                    "units": "N",
                },
            ),
        },
        coords={
            "x": (
                "x",
                fe.x,
                {"long_name": "node position along the borehole axis", "units": "m", "axis": "X"},
            ),
            "dof_node": (
                "dof",
                dof_node,
                {"long_name": "node index of the degree of freedom", "units": "1"},
            ),
            "dof_field": (
                "dof",
                dof_field,
                {
                    "long_name": "field of the degree of freedom "
                    "(u, v, w, theta_x, theta_y, theta_z)",
                    "units": "1",
                },
            ),
        },
        attrs={
            "title": "drillsim model: reduced basis and static state",
            "drillsim_file_kind": MODEL_FILE_KIND,
            **provenance_attrs(model.parameters),
            "model_parameters": canonical_json(model.parameters.to_dict()),
            "static_newton_iterations": np.int32(static.iterations),
            "static_relative_residual": float(static.residual),
        },
    )
    return dataset


def save_model(model: DrillstringModel, path: str | os.PathLike) -> Path:
    """Save a model to NetCDF atomically (see :func:`model_dataset`); returns the path."""
    return write_dataset_atomic(model_dataset(model), path)


def load_model(path: str | os.PathLike) -> DrillstringModel:
    """Load a model written by :func:`save_model` without redoing modes or statics.

    The finite element model is rebuilt from the stored parameters; the reduced basis and
    the static state are read from the file.

    Raises
    ------
    ValueError
        If the file is not a drillsim model file, its fingerprint does not match its
        parameters, or its arrays do not fit the rebuilt mesh.
    """
    path = Path(path)
    try:
        with xr.open_dataset(path, engine="netcdf4") as opened:
            dataset = opened.load()
    except FileNotFoundError:
        raise
    except Exception as exc:  # netCDF4/HDF5 raise OSError, RuntimeError, ValueError, ...
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(
            f"{path}: unreadable model file ({first}); delete it and rerun to rebuild it"
        ) from None
    if dataset.attrs.get("drillsim_file_kind") != MODEL_FILE_KIND:
        raise ValueError(
            f"{path}: not a drillsim model file (no drillsim_file_kind = "
            f"{MODEL_FILE_KIND!r} attribute)"
        )
    try:
        stored = json.loads(dataset.attrs["model_parameters"])
    except (KeyError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: unreadable model_parameters attribute ({exc})") from None
    parameters = ModelParameters.from_dict(stored)
    if config_fingerprint(parameters) != dataset.attrs.get("config_fingerprint"):
        raise ValueError(
            f"{path}: config_fingerprint does not match model_parameters (file edited or corrupted)"
        )
    fe = build_finite_element_model(parameters)
    vectors = np.asarray(dataset["basis_vectors"].values, dtype=float)
    if vectors.shape[0] != fe.n_dofs or dataset.sizes["x"] != fe.n_nodes:
        raise ValueError(
            f"{path}: basis has {vectors.shape[0]} DOFs and {dataset.sizes['x']} "
            f"nodes, the parameters give {fe.n_dofs} and {fe.n_nodes}"
        )
    # The matrices are rebuilt by this drillsim: a file from a version with other element
    # matrices would silently give a basis that is no longer M-orthonormal.
    gram = vectors.T @ (fe.mass @ vectors)
    if not np.allclose(gram, np.eye(gram.shape[0]), rtol=0.0, atol=1e-8):
        raise ValueError(
            f"{path}: the stored basis is not M-orthonormal for the mass matrix of "
            f"this drillsim ({__version__}); rebuild the model file"
        )
    basis = ReducedBasis(
        vectors=vectors,
        omega_squared=np.asarray(dataset["omega_squared"].values, dtype=float),
        kinds=tuple(str(k) for k in dataset["kind"].values),
    )
    static = StaticState(
        displacement=np.asarray(dataset["static_displacement"].values, dtype=float),
        contact_force=np.asarray(dataset["static_contact_force"].values, dtype=float),
        iterations=int(dataset.attrs["static_newton_iterations"]),
        residual=float(dataset.attrs["static_relative_residual"]),
    )
    return DrillstringModel(parameters=parameters, fe=fe, basis=basis, static=static)


def static_state_dataset(model: DrillstringModel) -> xr.Dataset:
    """The static state along the pipe: v, w, indentation r − gap and contact force.

    Parameters
    ----------
    model : DrillstringModel

    Returns
    -------
    xarray.Dataset
        Dimension ``x`` (node positions, m); variables ``v``, ``w`` (m), ``indentation``
        δ = √(v² + w²) − gap (m; > 0 where the pipe presses into the wall) and
        ``contact_force`` F_n (N, ≤ 0: the wall pushes the pipe towards the axis).
    """
    q = model.static.displacement
    v, w = q[V::DOFS_PER_NODE], q[W::DOFS_PER_NODE]
    p = model.parameters
    indentation = np.hypot(v, w) - p.gap
    return xr.Dataset(
        data_vars={
            "v": (
                "x",
                v,
                {"long_name": "lateral displacement v (along y, horizontal)", "units": "m"},
            ),
            "w": (
                "x",
                w,
                {
                    "long_name": "lateral displacement w (along z, up; gravity along -z)",
                    "units": "m",
                },
            ),
            "indentation": (
                "x",
                indentation,
                {
                    "long_name": "wall indentation r - gap, r = sqrt(v^2 + w^2) (> 0: in contact)",
                    "units": "m",
                },
            ),
            "contact_force": (
                "x",
                model.static.contact_force,
                {"long_name": "normal wall contact force F_n at each node (<= 0)", "units": "N"},
            ),
        },
        coords={
            "x": (
                "x",
                model.fe.x,
                {"long_name": "position along the borehole axis", "units": "m", "axis": "X"},
            )
        },
        attrs={
            "title": "drillsim static equilibrium under gravity with wall contact",
            **provenance_attrs(p),
            "gap_m": p.gap,
            "newton_iterations": np.int32(model.static.iterations),
            "relative_residual": float(model.static.residual),
        },
    )


# --------------------------------------------------------------------------------------
# Simulation results.

#: The per-realisation scalars: name → (result attribute, units, long_name), from the one
#: table of :mod:`drillsim.quantities`.
_SCALARS = {q.name: (q.attribute, q.units, q.long_name) for q in SCALARS}
_STEP_COUNTS = {
    "n_steps": "accepted time steps",
    "n_iterations": "iterations of the step equations",
    "n_tangents": "tangent rebuilds",
    "n_factorisations": "inversions of the iteration matrix (new step size or tangent)",
    "n_restarts": "accelerations re-derived from the equations of motion after a step "
    "rejected for creating energy",
    "rejected_contact": "steps rejected by the local error with a change of the contact set",
    "rejected_bit": "steps rejected by the local error with the bit leaving or hitting the rock",
    "rejected_error": "steps rejected by the local error, other",
    "rejected_iteration": "steps rejected because the iteration did not converge",
    "rejected_energy": "steps rejected because they created energy",
}
_STATION_SCALARS = {
    "station_impacts": ("station_impacts", "1", "number of wall impacts at the station node"),
    "station_contact_fraction": (
        "station_contact_fraction",
        "1",
        "fraction of the window with the station node on the wall",
    ),
    "station_max_contact_force": (
        "station_max_contact_force",
        "N",
        "largest wall normal force at the station",
    ),
}
_SERIES = {
    "bit_velocity": ("m s-1", "bit axial velocity"),
    "bit_speed": ("rad s-1", "bit rotation speed"),
    "bit_force": ("N", "bit-rock axial force F_BR"),
    "bit_torque": ("N m", "bit-rock torque T_BR"),
    "drive_force": ("N", "axial force applied by the drive at x = 0"),
    "drive_torque": ("N m", "torque applied by the drive at x = 0"),
    "n_contacts": ("1", "number of nodes touching the borehole wall"),
    "step_size": ("s", "smallest accepted time step since the previous output time"),
}
_STATION_SERIES = {
    "lateral_displacement": ("m", "lateral displacement sqrt(v^2 + w^2) at the stations"),
    "lateral_v": ("m", "lateral displacement v (horizontal, y) at the stations: orbit"),
    "lateral_w": ("m", "lateral displacement w (vertical, z, up) at the stations: orbit"),
    "contact_force": ("N", "wall normal force at the stations (negative: pushes inwards)"),
}


def simulation_dataset(
    result, attrs: Mapping[str, Any] | None = None, realizations=None
) -> xr.Dataset:
    """CF-style Dataset of a :class:`drillsim.dynamics.result.SimulationResult`.

    Dims ``realization``, ``time`` and ``station``; scalar coordinates ``V0`` (m/s) and
    ``Omega`` (rad/s) so that cells combine with :func:`xarray.combine_by_coords`.

    Parameters
    ----------
    result : SimulationResult
    attrs : mapping, optional
        Extra global attributes (provenance).
    realizations : array_like of int, optional
        Realisation indices (default 0 … B−1).
    """
    n_batch = result.rop.size
    index = np.arange(n_batch) if realizations is None else np.asarray(realizations, dtype=np.int64)
    data = {}
    for name, (attribute, units, long_name) in _SCALARS.items():
        data[name] = (
            "realization",
            np.asarray(getattr(result, attribute), dtype=float),
            {"units": units, "long_name": long_name},
        )
    data["status"] = (
        "realization",
        np.asarray(result.status, dtype=np.int8),
        {
            "units": "1",
            "long_name": "run status (0 ok, 1 failed)",
            "flag_values": np.array([0, 1], dtype=np.int8),
            "flag_meanings": "ok failed",
        },
    )
    data["failure_reason"] = (
        "realization",
        np.array([str(r) for r in result.failure_reason], dtype=object),
        {"units": "1", "long_name": "why a failed run failed (empty when ok)"},
    )
    for name, long_name in _STEP_COUNTS.items():
        data[name] = (
            "realization",
            np.asarray(result.step_counts[name], dtype=np.int64),
            {"units": "1", "long_name": long_name},
        )
    for name, (attribute, units, long_name) in _STATION_SCALARS.items():
        data[name] = (
            ("realization", "station"),
            np.asarray(getattr(result, attribute), dtype=float),
            {"units": units, "long_name": long_name},
        )
    for name, (units, long_name) in _SERIES.items():
        data[name] = (
            ("realization", "time"),
            result.series[name],
            {"units": units, "long_name": long_name},
        )
    for name, (units, long_name) in _STATION_SERIES.items():
        data[name] = (
            ("realization", "time", "station"),
            result.station_series[name],
            {"units": units, "long_name": long_name},
        )
    coords = {
        "realization": (
            "realization",
            index,
            {"units": "1", "long_name": "realisation index of the bit-rock parameters"},
        ),
        "time": ("time", result.times, {"units": "s", "long_name": "time"}),
        "station_x": (
            "station",
            result.station_positions,
            {"units": "m", "long_name": "station position x"},
        ),
        "V0": (
            (),
            result.drive_velocity,
            {"units": "m s-1", "long_name": "imposed axial velocity V0"},
        ),
        "Omega": (
            (),
            result.drive_speed,
            {"units": "rad s-1", "long_name": "imposed rotation speed Omega"},
        ),
    }
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(
        {
            "title": "drillsim simulation of one operating point",
            "t_start_s": result.t_start,
            "t_final_s": result.t_final,
            "analysis_window": f"[{result.t_start:g}, {result.t_final:g}] s: observables; "
            "energy audit over [0, t_final]",
            "time_step_s": result.time_step,
            "gap_m": result.gap,
            "n_steps": result.n_steps,
            "n_iterations": result.n_iterations,
            "n_rejected_steps": result.n_rejected,
            "drillsim_version": __version__,
        }
    )
    ds.attrs.update(dict(attrs or {}))
    return ds

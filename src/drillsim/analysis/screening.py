"""Screening of the open modelling choices against the paper's numbers (issue 10).

Each *hypothesis* is a set of config overrides (``model:`` and ``simulation:`` keys) for
a choice the paper leaves open: the initial state, the strain measure, the wall
parameters, the reduced basis. :func:`screen` runs every hypothesis at the paper's
operating points and returns one row per (hypothesis, point) with rop, efficiency,
max σ_VM, impacts, time off the rock and the energy audit; :func:`markdown_table` puts
them side by side with the paper's values
(docs/reproduction.md#what-the-paper-reports). ``benchmarks/screen_paper_regime.py``
is the command; ``docs/reproduction.md`` holds its output.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.units import KN, M_PER_H, MPA, RPM

#: The paper's operating points of interest (V0 m/h, Ω rpm) and what it reports there.
PAPER_POINTS = {
    (25.0, 50.0): "efficiency optimum, efficiency ≈ 16 %",
    (35.0, 60.0): "deterministic rop optimum, rop ≈ 90 m/h",
    (40.0, 70.0): "robust optimum, E[ROP] ≈ 58 m/h",
    (10.0, 70.0): "stress limit violated (max σ_VM > 650 MPa)",
}


@dataclass(frozen=True)
class Hypothesis:
    """A named set of overrides of the ``model:`` and ``simulation:`` sections."""

    name: str
    description: str
    model: Mapping[str, Any] = field(default_factory=dict)
    simulation: Mapping[str, Any] = field(default_factory=dict)


#: Rest start: the drive speeds up over 0.5 s (a few axial and torsional periods).
REST = {"initial_velocity": "rest", "drive_ramp_time": 0.5}

HYPOTHESES = (
    Hypothesis(
        "baseline", "resting on the wall, objective strains, 53-vector basis (the defaults)"
    ),
    Hypothesis(
        "straight",
        "released straight and centred, moving rigidly with the drive",
        model={"initial_state": "straight"},
    ),
    Hypothesis(
        "straight_rest",
        "straight and centred at rest, drive ramped up over 0.5 s",
        model={"initial_state": "straight"},
        simulation=REST,
    ),
    Hypothesis(
        "literal", "eq. 1 literal shear strains, resting start", model={"strain_measure": "literal"}
    ),
    Hypothesis(
        "literal_straight",
        "eq. 1 literal shear strains, straight start",
        model={"strain_measure": "literal", "initial_state": "straight"},
    ),
    Hypothesis(
        "paper_basis",
        "the paper's 49 modes without static corrections, resting start",
        model={"reduced_basis": {"static_corrections": []}},
    ),
    Hypothesis(
        "low_friction",
        "wall friction mu_FS = 0.1, straight start",
        model={"initial_state": "straight", "wall": {"friction": 0.1}},
    ),
    Hypothesis(
        "soft_wall",
        "softer wall k1 = 1e8 N/m, k2 = 1e14 N/m3, straight start",
        model={
            "initial_state": "straight",
            "wall": {"stiffness_linear": 1.0e8, "stiffness_cubic": 1.0e14},
        },
    ),
    Hypothesis(
        "literal_straight_paper_basis",
        "eq. 1 literal strains, straight start, the paper's 49 modes",
        model={
            "strain_measure": "literal",
            "initial_state": "straight",
            "reduced_basis": {"static_corrections": []},
        },
    ),
)


def _merge(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict:
    merged = copy.deepcopy(dict(base))
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def screen(
    hypotheses: Sequence[Hypothesis],
    points: Sequence[tuple[float, float]],
    t_final: float,
    model_base: Mapping[str, Any] | None = None,
    simulation_base: Mapping[str, Any] | None = None,
    log=None,
) -> list[dict]:
    """Run every hypothesis at every point (V0 m/h, Ω rpm) over [0, t_final].

    Parameters
    ----------
    hypotheses : sequence of Hypothesis
    points : sequence of (float, float)
        Operating points in m/h and rpm.
    t_final : float
        Window, s.
    model_base, simulation_base : mapping, optional
        Overrides applied before each hypothesis's (e.g. a coarser mesh for a cheap
        screening).
    log : callable, optional
        Called with a line of progress per run.

    Returns
    -------
    list of dict
        One row per run: hypothesis, V0_m_per_h, Omega_rpm, status, rop_m_per_h,
        efficiency, max_von_mises_mpa, n_impacts, max_contact_force_kn, off_rock_fraction,
        min_bit_velocity_m_per_h, energy_residual_relative, wall_time_s.
    """
    rows = []
    for hypothesis in hypotheses:
        model_config = _merge(model_base or {}, hypothesis.model)
        model = build_model(ModelParameters.from_dict(model_config))
        settings = SimulationSettings.from_dict(
            _merge(_merge(simulation_base or {}, hypothesis.simulation), {"t_final": t_final})
        )
        for v0, omega in points:
            started = time.perf_counter()
            result = simulate(model, v0 * M_PER_H, omega * RPM, settings, progress=False)
            row = {
                "hypothesis": hypothesis.name,
                "V0_m_per_h": v0,
                "Omega_rpm": omega,
                "status": int(result.status[0]),
                "rop_m_per_h": float(result.rop[0] / M_PER_H),
                "efficiency": float(result.efficiency[0]),
                "max_von_mises_mpa": float(result.max_von_mises[0] / MPA),
                "n_impacts": float(result.n_impacts[0]),
                "max_contact_force_kn": float(result.max_contact_force[0] / KN),
                "off_rock_fraction": float(result.off_rock_fraction[0]),
                "min_bit_velocity_m_per_h": float(
                    np.nanmin(result.series["bit_velocity"][0]) / M_PER_H
                ),
                "energy_residual_relative": float(result.relative_energy_residual[0]),
                "wall_time_s": time.perf_counter() - started,
            }
            rows.append(row)
            if log is not None:
                log(
                    f"{hypothesis.name:30s} {v0:5.1f} m/h {omega:5.1f} rpm: "
                    f"rop {row['rop_m_per_h']:7.2f} m/h, eff {row['efficiency']:.3f}, "
                    f"σ {row['max_von_mises_mpa']:6.1f} MPa, impacts {row['n_impacts']:5.0f}, "
                    f"off rock {100 * row['off_rock_fraction']:5.1f} %, "
                    f"audit {row['energy_residual_relative']:.1e}, {row['wall_time_s']:.1f} s"
                )
    return rows


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The screening rows as a markdown table, the paper's statement per point first."""
    lines = [
        "| hypothesis | V0 (m/h) | Ω (rpm) | rop (m/h) | efficiency | max σ_VM (MPa) | "
        "impacts | off rock (%) | min bit velocity (m/h) | audit | paper at this point |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        paper = PAPER_POINTS.get((row["V0_m_per_h"], row["Omega_rpm"]), "")
        if row["status"] != 0:
            lines.append(
                f"| {row['hypothesis']} | {row['V0_m_per_h']:g} | {row['Omega_rpm']:g} | "
                f"failed | | | | | | | {paper} |"
            )
            continue
        lines.append(
            f"| {row['hypothesis']} | {row['V0_m_per_h']:g} | {row['Omega_rpm']:g} | "
            f"{row['rop_m_per_h']:.2f} | {row['efficiency']:.3f} | {row['max_von_mises_mpa']:.1f} | "
            f"{row['n_impacts']:.0f} | {100 * row['off_rock_fraction']:.1f} | "
            f"{row['min_bit_velocity_m_per_h']:.1f} | {row['energy_residual_relative']:.1e} | {paper} |"
        )
    return "\n".join(lines)


def ranking(rows: Sequence[Mapping[str, Any]], key: str = "rop_m_per_h") -> list[str]:
    """Hypotheses ordered by the mean of ``key`` over their points (largest first)."""
    means: dict[str, list[float]] = {}
    for row in rows:
        if row["status"] == 0:
            means.setdefault(row["hypothesis"], []).append(row[key])
    return sorted(means, key=lambda name: -float(np.mean(means[name])))

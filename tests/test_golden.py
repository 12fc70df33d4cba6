"""Regression ("golden") values of the dynamics on a small model, static and straight start.

The values in ``tests/data/golden_dynamics.json`` were produced by
``python tests/data/make_golden_dynamics.py``; a change of the physics or of the integrator
that moves them beyond the tolerances below fails here, and regenerating them must be a
deliberate, explained commit.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, RPM

DATA = Path(__file__).parent / "data" / "golden_dynamics.json"
CASES = {
    "static_35_60": {"initial_state": "static"},
    "straight_35_60": {"initial_state": "straight"},
}
QUANTITIES = (
    "rop",
    "efficiency",
    "max_von_mises",
    "relative_energy_residual",
    "n_impacts",
    "max_contact_force",
    "max_line_load",
    "max_wall_force",
    "mean_wall_force",
    "work_input",
)
#: Relative tolerances: the static start is smooth; the bouncing one amplifies round-off.
TOLERANCE = {"static_35_60": 1e-7, "straight_35_60": 1e-5}


@cache
def observables(name: str) -> dict:
    model = build_model(
        ModelParameters.from_dict(
            {"n_elements": 40, **CASES[name], "reduced_basis": {"n_modes": 16}}
        )
    )
    result = simulate(
        model,
        35 * M_PER_H,
        60 * RPM,
        SimulationSettings(t_final=0.3, output_stride=5),
        progress=False,
    )
    return {q: float(np.asarray(getattr(result, q))[0]) for q in QUANTITIES}


@pytest.mark.parametrize("name", list(CASES))
def test_dynamics_match_golden_values(name):
    golden = json.loads(DATA.read_text())[name]
    ours = observables(name)
    for quantity in QUANTITIES:
        expected = golden[quantity]
        if quantity == "relative_energy_residual":
            # A small difference of large terms: compared on the scale of the input work.
            assert abs(ours[quantity] - expected) <= 1e-6, quantity
        else:
            assert ours[quantity] == pytest.approx(expected, rel=TOLERANCE[name], abs=1e-12), (
                quantity
            )
    if name.startswith("straight"):
        assert ours["n_impacts"] > 0

"""Verdicts with effect sizes and the cost estimate of a study (issue 20)."""

import math

import pytest

from drillsim.analysis.decisions import (
    DECISIVE,
    NOT_DECISIVE,
    NOT_DISTINGUISHABLE,
    decision,
    describe,
)
from drillsim.config import validate_config
from drillsim.pipeline.estimate import estimate
from drillsim.units import M_PER_H

RESOLUTION = 0.5 * M_PER_H


@pytest.mark.parametrize(
    "difference, low, high, expected",
    [
        (2.2e-8, 1e-8, 3e-8, NOT_DISTINGUISHABLE),  # a "decisive" p-value, a useless lead
        (1.0 * M_PER_H, 0.6 * M_PER_H, 1.4 * M_PER_H, DECISIVE),
        (1.0 * M_PER_H, -0.1 * M_PER_H, 2.1 * M_PER_H, NOT_DECISIVE),
        (1.0 * M_PER_H, 1.0 * M_PER_H, 1.0 * M_PER_H, DECISIVE),  # deterministic
        (math.nan, math.nan, math.nan, NOT_DECISIVE),  # no runner-up
    ],
)
def test_a_lead_below_the_resolution_is_not_distinguishable(difference, low, high, expected):
    assert decision(difference, low, high, RESOLUTION) == expected


def test_the_verdict_states_the_difference_its_interval_and_the_resolution():
    text = describe("E[ROP]", "m/h", M_PER_H, 2.2e-8, 1e-8, 3e-8, RESOLUTION, NOT_DISTINGUISHABLE)
    assert text.startswith(
        "not distinguishable: E[ROP] difference 7.92e-05 [3.6e-05, 0.000108] m/h"
    )
    assert "resolution of 0.5 m/h" in text


def test_the_estimate_counts_the_jobs_and_grows_with_the_study():
    tiny = validate_config(
        {
            "model": {"n_elements": 40, "reduced_basis": {"n_modes": 12}},
            "simulation": {"t_final": 0.04, "t_start": 0.0, "output_stride": 10},
            "study": {
                "efficiency_window": {
                    "V0_m_per_h": [10.0, 30.0],
                    "Omega_rpm": [45.0, 60.0],
                    "n_V0": 2,
                    "n_Omega": 2,
                },
                "rop_window": {
                    "V0_m_per_h": [10.0, 40.0],
                    "Omega_rpm": [45.0, 70.0],
                    "n_V0": 2,
                    "n_Omega": 2,
                },
                "convergence_cells": [[40.0, 45.0]],
            },
            "monte_carlo": {"n_realizations": 4, "block_size": 2},
        }
    )
    small = estimate(tiny, cores=2)
    # 1 model + 7 nominal cells + 4 cells × 2 blocks + 5 levels × (nominal + realisations)
    # + 3 level models + 9 post-processing jobs.
    assert small.simulation_jobs == 7 + 8 + 10 + 3
    assert small.jobs == 1 + 7 + 8 + 13 + 9
    assert small.wall_seconds == pytest.approx(small.core_seconds / 2)
    longer = dict(tiny, simulation=dict(tiny["simulation"], t_final=0.4))
    # Ten times the simulated time: the simulations (not the start-ups) cost ten times more.
    start_ups = 3.0 * (7 + 8 + 10) + 60.0  # the simulation jobs' start-ups, post-processing
    grown = estimate(longer, cores=2).core_seconds - start_ups
    assert grown == pytest.approx(10 * (small.core_seconds - start_ups), rel=0.05)
    assert "core-hours" in small.line() and "on 2 cores" in small.line()

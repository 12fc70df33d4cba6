"""drillsim.pipeline.estimate: the cost estimate of a study (issue 20)."""

import pytest

from drillsim.config import validate_config
from drillsim.pipeline.estimate import estimate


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

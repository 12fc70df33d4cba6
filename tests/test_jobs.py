"""drillsim.pipeline.jobs: the config a job reads, and its time estimate and runtime."""

import json

import pytest
import yaml

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.pipeline import jobs


def test_block_job_config_does_not_depend_on_the_number_of_realisations():
    base = {
        "simulation": {"t_final": 0.1},
        "monte_carlo": {"n_realizations": 8, "block_size": 4},
        "uncertainty": {
            "alpha": {"mean": 400.0, "dispersion": 0.005},
            "gamma": {"mean": 3e4, "dispersion": 0.01},
            "mu": {"mean": 0.4, "dispersion": 0.005},
            "seed": 1,
            "design": "random",
        },
    }
    more = json.loads(json.dumps(base))
    more["monte_carlo"]["n_realizations"] = 256
    assert jobs.block_job_config(base) == jobs.block_job_config(more)
    lhs = json.loads(json.dumps(base))
    lhs["uncertainty"]["design"] = "lhs"
    assert jobs.block_job_config(lhs)["monte_carlo"]["n_realizations"] == 8


def test_job_config_text_round_trips_through_yaml():
    data = {
        "simulation": SimulationSettings(tolerance=1e-6, time_step=2e-4).to_dict(),
        "model": ModelParameters().to_dict(),
    }
    text = jobs.job_config_text(data)
    assert "\n" not in text
    assert yaml.safe_load(text) == json.loads(json.dumps(data))


def test_simulation_estimates_follow_the_measured_costs():
    paper = {"simulation": {"t_final": 10.0}, "model": {}}
    # Measured (BENCHMARKS.md): 1.25-1.5 s/s per realisation at rest with the third wave's
    # defaults (127 vectors, tolerance 2.5e-8); the estimate may be conservative, never below.
    assert 15 <= jobs.simulation_seconds(paper, batch=1) <= 40
    assert 16 * 15 <= jobs.simulation_seconds(paper, batch=16) <= 16 * 40
    straight = {"simulation": {"t_final": 10.0}, "model": {"initial_state": "straight"}}
    assert jobs.simulation_seconds(straight, 1) >= 26
    literal = {
        "simulation": {"t_final": 10.0},
        "model": {"initial_state": "straight", "strain_measure": "literal"},
    }
    assert jobs.simulation_seconds(literal, 1) >= 300  # 120-300 s measured, loaded machine
    finer = {
        "simulation": {"t_final": 10.0, "step_control": "fixed", "time_step": 1.0e-4},
        "model": {"n_elements": 1000},
    }
    assert jobs.simulation_seconds(finer, 1) == pytest.approx(4 * jobs.simulation_seconds(paper, 1))


def test_runtime_has_a_start_up_budget_and_grows_with_the_attempt():
    assert jobs.runtime_minutes(0.0) == 1
    assert jobs.runtime_minutes(300.0) == 16  # (60 + 3 x 300) s
    assert jobs.runtime_minutes(300.0, attempt=2) == 32
    with pytest.raises(ValueError, match="attempt"):
        jobs.runtime_minutes(1.0, attempt=0)

"""Cost before work: how many jobs a study plans, and how long they take.

The estimate counts the jobs of a config the way the workflow lays them out (the model,
one nominal job per cell of both grids, one job per block of realisations of the rop grid,
the verification levels and the post-processing) and prices each simulation job with the
measured cost model of :func:`drillsim.pipeline.jobs.simulation_seconds` (one core, an
upper bound: BENCHMARKS.md) plus its start-up. Cached results are not subtracted: it is
the cost of the whole study from scratch.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from drillsim.pipeline import jobs, verification
from drillsim.pipeline.grids import StudyPlan
from drillsim.units import HOUR, MINUTE

#: Start-up of a job that loads the kernels, s (interpreter, imports, cache load).
JOB_STARTUP = 3.0

#: Post-processing jobs and their measured cost, s (aggregate to summary; BENCHMARKS.md).
POST_PROCESSING_SECONDS = 60.0

#: Above this many core-hours a run from a terminal asks for confirmation.
CONFIRM_CORE_HOURS = 2.0


@dataclass(frozen=True)
class Estimate:
    """Jobs and cost of a study (from scratch)."""

    jobs: int
    simulation_jobs: int
    core_seconds: float
    cores: int

    @property
    def core_hours(self) -> float:
        return self.core_seconds / HOUR

    @property
    def wall_seconds(self) -> float:
        """On ``cores`` cores, jobs side by side (one core each)."""
        return self.core_seconds / max(1, self.cores)

    def line(self) -> str:
        wall = self.wall_seconds
        shown = f"{wall / HOUR:.1f} h" if wall >= 1.5 * HOUR else f"{wall / MINUTE:.0f} min"
        return (
            f"estimate: {self.jobs} jobs ({self.simulation_jobs} simulations), "
            f"≈ {self.core_hours:.2g} core-hours, ≈ {shown} on {self.cores} "
            f"core{'s' if self.cores != 1 else ''} from scratch (cost model: "
            "drillsim.pipeline.jobs, an upper bound)"
        )


def estimate(config: Mapping[str, Any], cores: int = 1) -> Estimate:
    """The jobs and core-seconds of the study of a (validated) config."""
    plan = StudyPlan.from_config(config)
    nominal = len(plan.nominal_cells)
    blocks = len(plan.stochastic_cells) * plan.n_blocks
    seconds = nominal * (JOB_STARTUP + jobs.simulation_seconds(config, batch=1, expected=True))
    seconds += blocks * (
        JOB_STARTUP + jobs.simulation_seconds(config, batch=plan.block_size, expected=True)
    )
    levels = verification.levels(config)
    k = verification.settings(config)["n_realizations"]
    verify_jobs = 0
    for level in levels:
        level_config = dict(config)
        level_config["model"] = verification.model_section(config, level)
        level_config["simulation"] = verification.nominal_job_config(config, level)["simulation"]
        factor = 1.0 / level.factor ** (1 / 3) if level.check == "step_tolerance" else 1.0
        for _ in plan.convergence_cells:
            runs = (1 + k) * jobs.simulation_seconds(level_config, batch=1, expected=True) * factor
            seconds += runs + 2 * JOB_STARTUP
            verify_jobs += 2 if k else 1
        verify_jobs += 1 if level.needs_model else 0
    post = 8 + (1 if levels else 0)
    seconds += POST_PROCESSING_SECONDS
    return Estimate(
        jobs=1 + nominal + blocks + verify_jobs + post,
        simulation_jobs=nominal + blocks + verify_jobs,
        core_seconds=seconds,
        cores=int(cores),
    )

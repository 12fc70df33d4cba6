"""The tiny study through SLURM (profiles/slurm) gives the numbers of the local run.

Needs a SLURM cluster that this machine can submit to: `make cluster-test` (and .ci/run)
bring up a single-node one here first (scripts/slurm-local.sh). Without one the test is
skipped, saying why, unless DRILLSIM_REQUIRE_SLURM=1 (set by .ci/run and make cluster-test
once the cluster is up), which turns the skip into a failure.
"""

import os
import re
import shutil
import subprocess

import pytest
from pipeline_support import (
    OUTPUTS,
    assert_every_netcdf_opens,
    assert_same_numbers,
    job_stats,
    make_workdir,
    planned_jobs,
    snakemake,
)


def slurm_unavailable() -> str | None:
    """Why no SLURM cluster can run jobs from here (None when one can)."""
    for command in ("sbatch", "squeue", "sinfo"):
        if shutil.which(command) is None:
            return f"{command} not found (no SLURM client installed)"
    try:
        result = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
    except subprocess.TimeoutExpired:
        return "sinfo did not answer within 20 s (slurmctld not reachable)"
    if result.returncode != 0:
        lines = (result.stderr or result.stdout).strip().splitlines()
        return f"sinfo failed: {lines[-1] if lines else result.returncode}"
    states = set(result.stdout.split())
    if not states & {"idle", "mixed", "allocated", "completing"}:
        return f"no node up (sinfo states: {sorted(states) or 'none'})"
    return None


REASON = slurm_unavailable()
if REASON and os.environ.get("DRILLSIM_REQUIRE_SLURM") == "1":
    raise RuntimeError(f"DRILLSIM_REQUIRE_SLURM=1 but no SLURM cluster: {REASON}")
pytestmark = [
    # a whole pipeline run through SLURM: `make test-slow` and CI, not `make test`
    pytest.mark.slow,
    pytest.mark.skipif(
        REASON is not None,
        reason=f"no SLURM cluster ({REASON}); `make cluster-test` brings one up on this machine",
    ),
]


def test_the_tiny_study_through_slurm_gives_the_local_numbers(completed, tmp_path):
    workdir = make_workdir(tmp_path / "slurm")
    # The repository's profile as a user runs it; the local cluster has no accounts.
    result = snakemake(workdir, "--profile", "profiles/slurm", "--slurm-no-account", "all")
    text = result.stdout + result.stderr
    assert result.returncode == 0, text[-5000:]
    # Every job but the local `all` and `plots` went to SLURM, as one sbatch job each.
    submitted = re.findall(r"has been submitted with SLURM jobid (\d+)", text)
    jobs = job_stats(text)
    # The plan's 43 (25 of the study, 3 verification models, 12 runs at the convergence cell,
    # the checkpoint answer_cells, the verification rule, `all`) and, after the checkpoint,
    # the 18 runs at the optima's 3 other cells (6 levels each): 61, all but `all` on SLURM.
    assert sum(jobs.values()) == 43  # Snakemake's table before the checkpoint
    assert len(submitted) == 61 - jobs["all"] - jobs.get("plots", 0) == 60
    assert all((workdir / name).is_file() for name in OUTPUTS)
    assert_every_netcdf_opens(workdir)
    # The model, 7 nominal and 8 block files, 5 maps (intervals.nc included), the
    # convergence, and the verification's 3 models, 30 runs (6 levels × the convergence
    # cell's nominal and realisations + 3 optima cells' nominal) and its dataset.
    assert assert_same_numbers(completed, workdir) == 1 + 7 + 8 + 5 + 1 + 3 + 30 + 1
    assert planned_jobs(workdir) == {}

"""Helpers of the pipeline tests (tests/test_pipeline.py, tests/test_cluster.py).

The workflow (Snakefile, workflow/, config/, profiles/) is copied into a temporary
directory and run there, so the repository's results/ is untouched. The physics source
fingerprint is pointed at a copy of the package sources ($DRILLSIM_SOURCE_DIR) that a test
can edit. Jobs call `drillsim` from PATH: the environment puts this interpreter's bin
directory (the venv's) first, as `make` does.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

import drillsim

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = BIN / "snakemake"
PACKAGE = Path(drillsim.__file__).resolve().parent

#: The tiny study's home (config/tiny.yaml: study.name defaults to the file's stem).
TINY = "results/tiny"

OUTPUTS = [
    "results/tiny/model/model.nc",
    "results/tiny/maps/deterministic.nc",
    "results/tiny/maps/stochastic.nc",
    "results/tiny/maps/statistics.nc",
    "results/tiny/optima.json",
    "results/tiny/optima.csv",
    "results/tiny/optima.md",
    "results/tiny/comparison.csv",
    "results/tiny/comparison.md",
    "results/tiny/convergence/convergence.nc",
    "results/tiny/convergence/convergence.csv",
    "results/tiny/convergence/verdict.csv",
    "results/tiny/convergence/verdict.json",
    "results/tiny/maps/sensitivity.nc",
    "results/tiny/sensitivity.csv",
    "results/tiny/sensitivity.md",
    *(
        f"results/tiny/figures/{name}.png"
        for name in (
            "efficiency",
            "stress_margin",
            "rop",
            "mean_rop",
            "p_constraint",
            "optima",
            "time_histories",
            "convergence",
            "sensitivity",
        )
    ),
    "results/tiny/report/summary.rst",
    "results/tiny/report/summary.html",
    "results/tiny/report/provenance.rst",
    "results/tiny/report/fingerprint.txt",
]


def make_workdir(root: Path) -> Path:
    """A copy of the workflow, configs and profiles, with its own copy of the package sources."""
    root.mkdir(parents=True, exist_ok=True)
    shutil.copy2(REPO / "Snakefile", root / "Snakefile")
    for name in ("workflow", "config", "profiles"):
        shutil.copytree(REPO / name, root / name)
    shutil.copytree(PACKAGE, root / "source", ignore=shutil.ignore_patterns("__pycache__"))
    return root


def pipeline_env(workdir: Path) -> dict:
    """The environment of a pipeline run in ``workdir``: its source copy, the venv on PATH."""
    env = dict(os.environ)
    env["DRILLSIM_SOURCE_DIR"] = str(workdir / "source")
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    return env


def snakemake(workdir: Path, *args: str, config: str = "config/tiny.yaml"):
    command = [str(SNAKEMAKE), *args, "--configfile", config]
    return subprocess.run(
        command,
        cwd=workdir,
        env=pipeline_env(workdir),
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
    )


def job_stats(text: str) -> dict[str, int]:
    """The "Job stats" table of a Snakemake output, by rule ({} when nothing is to be done)."""
    if "Nothing to be done" in text or "Job stats:" not in text:
        return {}
    table = text.split("Job stats:", 1)[1]
    jobs = {}
    for line in table.splitlines()[3:]:
        match = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not match or match[1] == "total":
            break
        jobs[match[1]] = int(match[2])
    return jobs


def planned_jobs(workdir: Path, config: str = "config/tiny.yaml") -> dict[str, int]:
    """Jobs a dry run of `all` would run, by rule ({} when nothing is to be done)."""
    result = snakemake(workdir, "all", "--dry-run", config=config)
    assert result.returncode == 0, result.stderr + result.stdout
    return job_stats(result.stdout + result.stderr)


def result_files(workdir: Path) -> list[str]:
    """Every NetCDF file under results/ (every study's cells, model, maps, convergence),
    relative, sorted; the writers' hidden temporary files left out."""
    return sorted(
        str(p.relative_to(workdir))
        for p in (workdir / "results").rglob("*.nc")
        if not p.name.startswith(".")
    )


def assert_same_numbers(expected: Path, actual: Path) -> int:
    """Every NetCDF file of ``expected``'s results is in ``actual`` with identical contents
    (values, coordinates, attributes; NaN equal to NaN). Returns the number of files."""
    names = result_files(expected)
    assert result_files(actual) == names
    for name in names:
        with xr.open_dataset(expected / name) as a, xr.open_dataset(actual / name) as b:
            a, b = a.load(), b.load()
            assert set(a.data_vars) == set(b.data_vars), name
            for variable in a.data_vars:
                x, y = a[variable].values, b[variable].values
                if x.dtype.kind == "f":
                    np.testing.assert_array_equal(x, y, err_msg=f"{name}: {variable}")
                else:
                    assert x.tolist() == y.tolist(), f"{name}: {variable}"
            xr.testing.assert_identical(a, b)
    return len(names)


def assert_every_netcdf_opens(workdir: Path) -> None:
    """Every NetCDF file under results/ opens and reads; no temporary file is left."""
    for name in result_files(workdir):
        with xr.open_dataset(workdir / name) as ds:
            ds.load()
    leftovers = [str(p) for p in (workdir / "results").rglob(".*.tmp.*")]
    assert not leftovers, leftovers


def default_interrupt_handling() -> None:
    """``preexec_fn`` of a child that a test interrupts: SIGINT back to its default.

    A shell starts background commands with SIGINT ignored, and an ignored signal stays
    ignored across exec (Python then installs no KeyboardInterrupt handler): a suite run
    in the background would otherwise test a child that cannot be interrupted.
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)

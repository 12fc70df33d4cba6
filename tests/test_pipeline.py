"""End-to-end tests of the Snakemake pipeline on config/tiny.yaml.

The workflow (Snakefile, workflow/, config/) is copied into a temporary directory and run
there, so the repository's results/ is untouched. The physics source fingerprint is
pointed at a copy of the package sources ($DRILLSIM_SOURCE_DIR) that a test can edit.
Rerun behaviours are asserted on the job counts of dry runs ("Job stats" table).
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import xarray as xr
import yaml

import drillsim

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
PACKAGE = Path(drillsim.__file__).resolve().parent

OUTPUTS = [
    "results/model/model.nc",
    "results/maps/deterministic.nc", "results/maps/stochastic.nc", "results/maps/statistics.nc",
    "results/optima.json", "results/optima.csv", "results/optima.md",
    "results/comparison.csv", "results/comparison.md",
    "results/convergence/convergence.nc", "results/convergence/convergence.csv",
    "results/convergence/verdict.csv", "results/convergence/verdict.json",
    *(f"results/figures/{name}.png" for name in
      ("efficiency", "stress_margin", "rop", "mean_rop", "p_constraint", "optima",
       "time_histories", "convergence")),
]
PLOT_RULES = {"plot_maps", "plot_time_histories", "plot_convergence"}
DOWNSTREAM = {"aggregate", "optimize", "convergence", *PLOT_RULES, "all"}
TINY_CELLS = {"nominal": 7, "stochastic": 4, "blocks_per_cell": 2}

pytestmark = pytest.mark.skipif(not SNAKEMAKE.exists(), reason="snakemake not installed")


def make_workdir(root: Path) -> Path:
    """A copy of the workflow and configs, with its own copy of the package sources."""
    root.mkdir(parents=True, exist_ok=True)
    shutil.copy2(REPO / "Snakefile", root / "Snakefile")
    for name in ("workflow", "config"):
        shutil.copytree(REPO / name, root / name)
    shutil.copytree(PACKAGE, root / "source", ignore=shutil.ignore_patterns("__pycache__"))
    return root


def snakemake(workdir: Path, *args: str, config: str = "config/tiny.yaml", timeout=600):
    env = dict(os.environ)
    env["DRILLSIM_SOURCE_DIR"] = str(workdir / "source")
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    command = [str(SNAKEMAKE), *args, "--configfile", config]
    return subprocess.run(command, cwd=workdir, env=env, capture_output=True, text=True,
                          timeout=timeout)


def planned_jobs(workdir: Path, config: str = "config/tiny.yaml") -> dict[str, int]:
    """Jobs a dry run of `all` would run, by rule ({} when nothing is to be done)."""
    result = snakemake(workdir, "all", "--dry-run", config=config)
    assert result.returncode == 0, result.stderr + result.stdout
    text = result.stdout + result.stderr
    if "Nothing to be done" in text:
        return {}
    table = text.split("Job stats:", 1)[1]
    jobs = {}
    for line in table.splitlines()[3:]:
        match = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not match or match[1] == "total":
            break
        jobs[match[1]] = int(match[2])
    return jobs


def write_variant(workdir: Path, name: str, edit) -> str:
    """config/<name>.yaml: tiny.yaml edited in place by ``edit(dict)``."""
    data = yaml.safe_load((workdir / "config" / "tiny.yaml").read_text())
    edit(data)
    (workdir / "config" / f"{name}.yaml").write_text(yaml.safe_dump(data))
    return f"config/{name}.yaml"


@pytest.fixture(scope="module")
def completed(tmp_path_factory):
    """The tiny pipeline run to completion once; returns its directory.

    (Its wall time is measured by the benchmarks, not asserted here.)
    """
    workdir = make_workdir(tmp_path_factory.mktemp("pipeline") / "work")
    result = snakemake(workdir, "--cores", "2", "all")
    assert result.returncode == 0, result.stderr[-5000:]
    return workdir


# ------------------------------------------------------------------------ outputs


def test_every_declared_output_exists(completed):
    workdir = completed
    missing = [name for name in OUTPUTS if not (workdir / name).is_file()]
    assert not missing


def test_cell_files_and_logs(completed):
    workdir = completed
    cells = sorted((workdir / "results" / "cells").glob("V0~*/Omega~*"))
    assert len(cells) == TINY_CELLS["nominal"]
    assert all((c / "nominal.nc").is_file() for c in cells)
    blocks = sorted((workdir / "results" / "cells").glob("V0~*/Omega~*/block~*.nc"))
    assert len(blocks) == TINY_CELLS["stochastic"] * TINY_CELLS["blocks_per_cell"]
    with xr.open_dataset(blocks[0]) as block:
        assert block.sizes["realization"] == 2
        assert {"rop", "max_von_mises", "status", "alpha_br"} <= set(block.data_vars)
    log = (workdir / "logs" / "cells" / cells[0].relative_to(workdir / "results" / "cells")
           / "nominal.log").read_text()
    assert "wrote results/cells/" in log


def test_maps_carry_documented_variables_with_units(completed):
    workdir = completed
    expected = {
        "deterministic": ({"V0", "Omega"}, {"rop", "efficiency", "max_von_mises", "stress_margin",
                                            "status"}),
        "stochastic": ({"V0", "Omega", "realization"}, {"rop", "efficiency", "max_von_mises",
                                                        "status", "alpha_br", "gamma_br", "mu_br"}),
        "statistics": ({"V0", "Omega", "quantile"}, {"mean_rop", "mean_rop_se", "mean_rop_low",
                                                     "mean_rop_high", "p_constraint",
                                                     "p_constraint_low", "p_constraint_high",
                                                     "n_failed"}),
    }
    for name, (dims, variables) in expected.items():
        with xr.open_dataset(workdir / "results" / "maps" / f"{name}.nc") as ds:
            assert set(ds.dims) == dims, name
            assert variables <= set(ds.data_vars), name
            for variable in variables | {"V0", "Omega"}:
                assert ds[variable].attrs.get("units"), (name, variable)
            assert ds["V0"].attrs["units"] == "m s-1" and ds["Omega"].attrs["units"] == "rad s-1"
            assert "config_fingerprint" in ds.attrs and "drillsim_version" in ds.attrs
    with xr.open_dataset(workdir / "results" / "maps" / "stochastic.nc") as ds:
        assert ds.sizes["realization"] == 4
        assert ds["realization"].values.tolist() == [0, 1, 2, 3]


def test_optima_and_comparison(completed):
    workdir = completed
    optima = json.loads((workdir / "results" / "optima.json").read_text())
    for name in ("efficiency_optimum", "deterministic_rop_optimum", "robust_rop_optimum"):
        assert name in optima
        assert optima[name]["feasible"], optima[name]
    det = optima["deterministic_rop_optimum"]
    assert {"V0", "Omega", "V0_m_per_h", "Omega_rpm", "value", "stress_margin"} <= set(det)
    assert det["V0"] == pytest.approx(det["V0_m_per_h"] / 3600)
    robust = optima["robust_rop_optimum"]
    assert robust["verdict"] in ("decisive", "not decisive")
    assert {"mean_rop", "p_constraint"} <= set(robust["optimum"])
    comparison = (workdir / "results" / "comparison.csv").read_text().splitlines()
    assert comparison[0] == "result,quantity,unit,paper,ours,difference"
    assert len(comparison) == 1 + 9
    verdict = json.loads((workdir / "results" / "convergence" / "verdict.json").read_text())
    assert verdict["cells"][0]["role"] == "robust_optimum"


def test_report_builds(completed):
    workdir = completed
    result = snakemake(workdir, "all", "--report", "report.html")
    assert result.returncode == 0, result.stderr[-3000:]
    assert (workdir / "report.html").stat().st_size > 10_000


# ------------------------------------------------------------------------ reruns


def test_a_complete_run_has_nothing_left_to_do(completed):
    assert planned_jobs(completed) == {}


def test_adding_a_grid_point_runs_only_the_new_cells(completed):
    workdir = completed
    config = write_variant(workdir, "more_v0",
                           lambda c: c["study"]["rop_window"].update(n_V0=3))  # + V0 = 25 m/h
    jobs = planned_jobs(workdir, config)
    assert jobs == {"simulate_nominal": 2, "simulate_block": 4,
                    **{rule: 1 for rule in DOWNSTREAM}}


def test_changing_a_model_parameter_reruns_the_model_and_every_cell(completed):
    workdir = completed
    config = write_variant(workdir, "damping", lambda c: c["model"].update(damping=0.02))
    jobs = planned_jobs(workdir, config)
    assert jobs == {"model": 1, "simulate_nominal": 7, "simulate_block": 8,
                    **{rule: 1 for rule in DOWNSTREAM}}


def test_changing_a_simulation_setting_reruns_every_cell_but_not_the_model(completed):
    workdir = completed
    config = write_variant(workdir, "tolerance",
                           lambda c: c["simulation"].update(tolerance=1.0e-7))
    jobs = planned_jobs(workdir, config)
    assert jobs == {"simulate_nominal": 7, "simulate_block": 8,
                    **{rule: 1 for rule in DOWNSTREAM}}


def test_changing_a_plot_option_reruns_only_the_plots(completed):
    workdir = completed
    config = write_variant(workdir, "dpi", lambda c: c.setdefault("plots", {}).update(dpi=90))
    assert planned_jobs(workdir, config) == {**{rule: 1 for rule in PLOT_RULES}, "all": 1}


def test_changing_the_uts_reruns_no_simulation(completed):
    workdir = completed
    config = write_variant(workdir, "uts", lambda c: c["study"].update(uts_pa=600.0e+6))
    assert planned_jobs(workdir, config) == {rule: 1 for rule in DOWNSTREAM}


def test_editing_the_physics_source_reruns_the_model_and_every_cell(completed):
    workdir = completed
    forces = workdir / "source" / "forces.py"
    original = forces.read_text()
    try:
        forces.write_text(original + "\n# an edit of the physics\n")
        jobs = planned_jobs(workdir)
    finally:
        forces.write_text(original)
    assert jobs == {"model": 1, "simulate_nominal": 7, "simulate_block": 8,
                    **{rule: 1 for rule in DOWNSTREAM}}
    assert planned_jobs(workdir) == {}


def test_editing_the_plotting_source_reruns_only_the_plots(completed):
    workdir = completed
    plots = workdir / "source" / "plots.py"
    original = plots.read_text()
    try:
        plots.write_text(original + "\n# restyled\n")
        jobs = planned_jobs(workdir)
    finally:
        plots.write_text(original)
    assert jobs == {**{rule: 1 for rule in PLOT_RULES}, "all": 1}


def test_raising_n_realizations_adds_only_new_blocks(completed):
    workdir = completed
    config = write_variant(workdir, "more_realizations",
                           lambda c: c["monte_carlo"].update(n_realizations=6))
    jobs = planned_jobs(workdir, config)
    assert jobs == {"simulate_block": 4, **{rule: 1 for rule in DOWNSTREAM}}


# ------------------------------------------------------------------------ interruption


def test_a_killed_run_completes_when_started_again(tmp_path):
    workdir = make_workdir(tmp_path / "work")
    env = dict(os.environ, DRILLSIM_SOURCE_DIR=str(workdir / "source"))
    process = subprocess.Popen([str(SNAKEMAKE), "--cores", "2", "all", "--configfile",
                                "config/tiny.yaml"], cwd=workdir, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    cells = workdir / "results" / "cells"
    try:
        deadline = time.monotonic() + 120
        while not list(cells.glob("*/*/block~*.nc")) and time.monotonic() < deadline:
            assert process.poll() is None, "the run ended before it could be killed"
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # Snakemake and its running jobs, no cleanup
        process.wait()
    assert not (workdir / "results" / "optima.json").exists(), "killed too late"
    # A hard kill leaves Snakemake's lock and its incomplete-job markers behind.
    unlock = subprocess.run([str(SNAKEMAKE), "--unlock", "--configfile", "config/tiny.yaml"],
                            cwd=workdir, env=env, capture_output=True, text=True, timeout=120)
    assert unlock.returncode == 0, unlock.stderr[-3000:]
    resumed = subprocess.run([str(SNAKEMAKE), "--cores", "2", "all", "--configfile",
                              "config/tiny.yaml", "--rerun-incomplete"], cwd=workdir, env=env,
                             capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-5000:]
    assert all((workdir / name).is_file() for name in OUTPUTS)
    for path in cells.glob("*/*/*.nc"):  # every cell file is whole
        with xr.open_dataset(path) as ds:
            assert ds["rop"].size >= 1
    assert planned_jobs(workdir) == {}


# ------------------------------------------------------------------------ bad configs


@pytest.mark.parametrize("edit, key", [
    (lambda c: c["model"].update(n_elements="many"), "model.n_elements"),
    (lambda c: c["study"].update(p_risk=1.5), "study.p_risk"),
    (lambda c: c["study"]["rop_window"].update(V0_m_per_h=[40.0, 10.0]),
     "study.rop_window.V0_m_per_h"),
    (lambda c: c["study"].update(colour="red"), "study.colour"),
    (lambda c: c["model"].update(borehole_radius=0.07), "model.borehole_radius"),
    (lambda c: c["uncertainty"].update(mu={"mean": 0.8, "dispersion": 0.6}),
     "uncertainty.mu.dispersion"),
], ids=["wrong-type", "out-of-range", "inverted-window", "unknown-key", "cross-field",
        "beta-law"])
def test_a_bad_config_stops_before_any_job(tmp_path, edit, key):
    workdir = make_workdir(tmp_path / "work")

    def edit_with_sections(c):
        c.setdefault("uncertainty", {})
        edit(c)

    config = write_variant(workdir, "bad", edit_with_sections)
    result = snakemake(workdir, "--cores", "1", "all", config=config)
    assert result.returncode != 0
    assert f"invalid config: {key}" in result.stderr + result.stdout
    assert not (workdir / "results").exists()

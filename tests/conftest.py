"""Fixtures shared by several test files: the pipeline run, a tiny model, synthetic cells."""

import pytest
import yaml
from pipeline_support import SNAKEMAKE, make_workdir, snakemake
from study_support import config, rop_of, synthetic_cell, window

from drillsim.config import ModelParameters
from drillsim.pipeline import grids
from drillsim.pipeline.grids import Cell, StudyPlan


def pytest_configure(config):
    """With pytest-xdist (``make test`` runs two workers), compile the kernels once, here in
    the controller, before the workers start: two workers would otherwise both compile them
    into the same cache. Nothing happens when the cache of these sources is already full."""
    if getattr(config.option, "numprocesses", None) and not hasattr(config, "workerinput"):
        from drillsim.dynamics.simulate import compile_kernels_once

        compile_kernels_once()


def pytest_collection_modifyitems(config, items):
    """The tests that read the tiny pipeline run share one xdist worker (``--dist
    loadgroup``), so that the run (a minute) is made once per session, not once per worker."""
    for item in items:
        if "completed" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group("tiny_pipeline"))


@pytest.fixture(scope="session")
def completed(tmp_path_factory):
    """The tiny pipeline run to completion once, locally; returns its directory.

    Tests may read it and run dry runs in it; a test that changes results works on a copy.
    """
    if not SNAKEMAKE.exists():
        pytest.skip(f"snakemake not installed ({SNAKEMAKE})")
    workdir = make_workdir(tmp_path_factory.mktemp("pipeline") / "work")
    result = snakemake(workdir, "--cores", "2", "all")
    assert result.returncode == 0, result.stderr[-5000:]
    return workdir


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A 40-element model file and a config of 0.01 s runs."""
    from drillsim.io.files import save_model
    from drillsim.model.build import build_model

    root = tmp_path_factory.mktemp("cells")
    model = build_model(
        ModelParameters.from_dict({"n_elements": 40, "reduced_basis": {"n_modes": 12}})
    )
    save_model(model, root / "model.nc")
    config = {
        "simulation": {"t_final": 0.01, "time_step": 2.0e-4, "output_stride": 10},
        "uncertainty": {
            "alpha": {"mean": 400.0, "dispersion": 0.05},
            "gamma": {"mean": 3.0e4, "dispersion": 0.05},
            "mu": {"mean": 0.4, "dispersion": 0.05},
            "seed": 7,
            "design": "random",
        },
        "monte_carlo": {"n_realizations": 4, "block_size": 2},
    }
    (root / "config.yaml").write_text(yaml.safe_dump(config))
    return root


@pytest.fixture
def written_cells(tmp_path):
    plan = StudyPlan.from_config(
        config(
            rop_window=window(n_v0=2, n_omega=2), efficiency_window=window((10, 30), (45, 60), 2, 2)
        )
    )
    nominal = {}
    for cell in plan.nominal_cells:
        path = tmp_path / grids.nominal_path(cell, plan.cells_dir)
        path.parent.mkdir(parents=True)
        stress = 700e6 if cell == Cell(40, 70) else 300e6  # the corner breaks the string
        synthetic_cell(cell, [0], rop_of(cell), stress=stress).to_netcdf(path)
        nominal[cell] = path
    blocks = []
    for cell in plan.stochastic_cells:
        for k in range(plan.n_blocks):
            indices = list(plan.block_realizations(k))
            path = tmp_path / grids.block_path(cell, k, plan.cells_dir)
            synthetic_cell(cell, indices, rop_of(cell)).to_netcdf(path)
            blocks.append(path)
    return plan, nominal, blocks

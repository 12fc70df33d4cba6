"""Fixtures shared by the pipeline tests."""

import pytest
from pipeline_support import SNAKEMAKE, make_workdir, snakemake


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

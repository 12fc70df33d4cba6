"""Snakemake script of rule `sensitivity`: Sobol' indices per cell from a polynomial chaos
expansion on the realisations (drillsim.analysis.sensitivity, drillsim.pipeline.tables)."""

import xarray as xr

from drillsim.analysis import sensitivity
from drillsim.analysis.collocation_cells import CollocationDesign
from drillsim.io.atomic import write_dataset_atomic
from drillsim.pipeline import jobs, tables
from drillsim.uq import montecarlo
from drillsim.uq.laws import UncertaintyStudy

with jobs.job_log(snakemake.log[0]):
    config = jobs.script_config(snakemake, "sensitivity.py")
    study = UncertaintyStudy.from_config(montecarlo.uncertainty_section(config))
    settings = sensitivity.SensitivitySettings.from_config(config["sensitivity"])
    # collocation: the indices of the expansion the statistics come from (issue 30)
    design = CollocationDesign(study) if study.is_collocation else None
    with xr.open_dataset(snakemake.input.stochastic) as stochastic:
        dataset = sensitivity.sensitivity_map(
            stochastic.load(), study.laws, settings, design=design
        )
    write_dataset_atomic(dataset, snakemake.output.dataset)
    rows = tables.sensitivity_rows(dataset)
    tables.write_table(
        rows,
        tables.SENSITIVITY_FIELDS,
        snakemake.output.table,
        snakemake.output.table_md,
        title=(
            "Sobol' indices per cell (polynomial chaos "
            + ("projected on the collocation nodes)" if design else "on the realisations)")
        ),
    )
    for row in rows:
        print(row)

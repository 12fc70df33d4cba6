"""Snakemake script of rule `sensitivity`: Sobol' indices per cell from a polynomial chaos
expansion on the realisations (drillsim.analysis.sensitivity, drillsim.pipeline.tables)."""

import xarray as xr

from drillsim.analysis import sensitivity
from drillsim.io.atomic import write_dataset_atomic
from drillsim.pipeline import jobs, tables
from drillsim.uq import montecarlo
from drillsim.uq.laws import UncertaintyStudy

with jobs.job_log(snakemake.log[0]):
    config = jobs.script_config(snakemake, "sensitivity.py")
    laws = UncertaintyStudy.from_config(montecarlo.uncertainty_section(config)).laws
    settings = sensitivity.SensitivitySettings.from_config(config["sensitivity"])
    with xr.open_dataset(snakemake.input.stochastic) as stochastic:
        dataset = sensitivity.sensitivity_map(stochastic.load(), laws, settings)
    write_dataset_atomic(dataset, snakemake.output.dataset)
    rows = tables.sensitivity_rows(dataset)
    tables.write_table(
        rows,
        tables.SENSITIVITY_FIELDS,
        snakemake.output.table,
        snakemake.output.table_md,
        title="Sobol' indices per cell (polynomial chaos on the realisations)",
    )
    for row in rows:
        print(row)

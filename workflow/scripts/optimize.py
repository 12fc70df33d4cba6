"""Snakemake script of rule `optimize`: optima (JSON, CSV, Markdown) and the comparison
with the paper (drillsim.study, drillsim.analysis)."""

import xarray as xr

from drillsim import study
from drillsim.analysis import COMPARISON_FIELDS

with study.job_log(snakemake.log[0]):
    plan = study.StudyPlan.from_config(snakemake.config)
    with xr.open_dataset(snakemake.input.deterministic) as deterministic, \
            xr.open_dataset(snakemake.input.statistics) as statistics, \
            xr.open_dataset(snakemake.input.stochastic) as stochastic:
        optima = study.find_optima(deterministic.load(), statistics.load(), plan,
                                   stochastic=stochastic.load())
    study.write_json_atomic(optima, snakemake.output.json)
    study.write_table(study.optima_rows(optima), study.OPTIMA_FIELDS, snakemake.output.csv,
                      snakemake.output.md, title="Optima of the drillsim study")
    study.write_table(study.comparison_rows(optima), COMPARISON_FIELDS,
                      snakemake.output.comparison, snakemake.output.comparison_md,
                      title="Comparison with Cunha Jr, Soize & Sampaio (2015)")
    for row in study.optima_rows(optima):
        print(row)

"""Snakemake script of rule `convergence`: conv(N) and verdicts at the robust optimum and
the configured cells (drillsim.study, drillsim.statistics)."""

import json

import xarray as xr

from drillsim import study
from drillsim.io import write_dataset_atomic

with study.job_log(snakemake.log[0]):
    plan = study.StudyPlan.from_config(snakemake.config)
    with open(snakemake.input.optima) as handle:
        optima = json.load(handle)
    with xr.open_dataset(snakemake.input.stochastic) as stochastic:
        stochastic = stochastic.load()
    cells = study.convergence_cells(plan, optima)
    dataset, verdicts = study.convergence_study(stochastic, cells, plan.convergence_rel_tol,
                                                plan.confidence)
    write_dataset_atomic(dataset, snakemake.output.dataset)
    study.write_table(study.convergence_table(dataset), study.CONVERGENCE_CURVE_FIELDS,
                      snakemake.output.curves)
    study.write_table(verdicts, study.CONVERGENCE_FIELDS, snakemake.output.verdict)
    study.write_json_atomic({"cells": verdicts}, snakemake.output.verdict_json)
    for verdict in verdicts:
        print(verdict)

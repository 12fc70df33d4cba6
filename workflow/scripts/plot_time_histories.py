"""Snakemake script of rule `plot_time_histories`: bit velocity, bit speed and forces
of one nominal cell (drillsim.plots)."""

import json

from drillsim import plots
from drillsim.pipeline import grids, jobs

with jobs.job_log(snakemake.log[0]):
    options = plots.PlotOptions.from_config(snakemake.config["plots"])
    with open(snakemake.input.optima) as handle:
        optima = json.load(handle)
    cell = plots.time_history_cell(options, optima)
    plots.time_history_figure(
        grids.nominal_path(cell, grids.StudyPlan.from_config(snakemake.config).cells_dir),
        cell,
        options,
        snakemake.output[0],
    )

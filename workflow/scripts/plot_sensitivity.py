"""Snakemake script of rule `plot_sensitivity`: dominant parameter per cell and the
Sobol' indices at the robust optimum (drillsim.plots)."""

import json

import xarray as xr

from drillsim import plots
from drillsim.pipeline import jobs

with jobs.job_log(snakemake.log[0]):
    config = jobs.script_config(snakemake, "plot_sensitivity.py")
    options = plots.PlotOptions.from_config(config["plots"])
    with open(snakemake.input.optima) as handle:
        optima = json.load(handle)
    with xr.open_dataset(snakemake.input.dataset) as dataset:
        plots.sensitivity_figure(dataset.load(), optima, options, snakemake.output[0])

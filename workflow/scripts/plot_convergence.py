"""Snakemake script of rule `plot_convergence`: conv(N) and the running mean of the ROP
with its confidence band (drillsim.plots)."""

import json

import xarray as xr

from drillsim import plots
from drillsim.pipeline import jobs

with jobs.job_log(snakemake.log[0]):
    config = jobs.script_config(snakemake, "plot_convergence.py")
    options = plots.PlotOptions.from_config(config["plots"])
    with open(snakemake.input.verdict) as handle:
        verdicts = json.load(handle)["cells"]
    with xr.open_dataset(snakemake.input.dataset) as dataset:
        plots.convergence_figure(dataset.load(), verdicts, options, snakemake.output[0])

"""Snakemake script of rule `summary`: the report's tables as rst and HTML
(drillsim.report)."""

import csv
import json

import xarray as xr

from drillsim import report
from drillsim.io import atomic
from drillsim.pipeline import jobs

with jobs.job_log(snakemake.log[0]):
    config = jobs.script_config(snakemake, "summary.py")
    with open(snakemake.input.optima) as handle:
        optima = json.load(handle)
    with open(snakemake.input.comparison, newline="") as handle:
        comparison = list(csv.DictReader(handle))
    with open(snakemake.input.verdicts) as handle:
        verdicts = json.load(handle)["cells"]
    with open(snakemake.input.sensitivity, newline="") as handle:
        sensitivity = list(csv.DictReader(handle))
    verification = []
    if snakemake.input.verification:
        with open(snakemake.input.verification, newline="") as handle:
            verification = list(csv.DictReader(handle))
    with xr.open_dataset(snakemake.input.stochastic) as stochastic:
        attrs = dict(stochastic.attrs)
    with xr.open_dataset(snakemake.input.statistics) as statistics:
        statistics = statistics.load()
    provenance = {
        "config files": config["_report"]["config_files"],
        "config fingerprint (sha256 of the merged config but plots)": snakemake.params.fingerprint,
        "drillsim version": attrs.get("drillsim_version", "unknown"),
        "model fingerprint (config_fingerprint of the cell files)": attrs.get(
            "config_fingerprint", "unknown"
        ),
        "physics source fingerprint": attrs.get("source_fingerprint", "unknown"),
    }
    text = report.summary_rst(
        optima, comparison, verdicts, sensitivity, provenance, verification, statistics
    )
    atomic.write_text_atomic(report.provenance_rst(config, provenance), snakemake.output.provenance)
    atomic.write_text_atomic(text, snakemake.output.rst)
    atomic.write_text_atomic(snakemake.params.fingerprint + "\n", snakemake.output.fingerprint)
    atomic.write_text_atomic(report.summary_html(text), snakemake.output.html)
    print(f"wrote {snakemake.output.rst} and {snakemake.output.html}")

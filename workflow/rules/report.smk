# The report's front page (`snakemake all --report report.html`): the optima, the
# comparison with the paper, the convergence verdicts and the Sobol' indices as tables
# (drillsim.report), written to results/<study>/report/summary.rst, which the front page
# (workflow/report/workflow.rst) and the caption of results/<study>/report/summary.html include;
# results/<study>/report/provenance.rst, the config the results come from, is included by every
# figure's caption.

# Where the results come from. The config files of this invocation go into config as
# config["_report"] (after validation) rather than into the params, so that the same config
# under another file name reruns nothing: the summary script declares
# _report.config_files, a run-context entry its job takes from Snakemake's config
# (drillsim.pipeline.declarations.RUN_CONTEXT), not from its params. Its params hold the
# fingerprint of the merged, validated config without its plots section (figure options
# rerun the plot rules only).
REPORT_FINGERPRINT = provenance.fingerprint(
    {key: value for key, value in config.items() if key not in ("plots", "_report")}
)
# `snakemake all --report` builds the report from the files of results/<study>/ as they
# are: it refuses them (one line, exit 1) unless they were made with this config.
if workflow.is_main_process and any(arg.split("=")[0] == "--report" for arg in sys.argv):
    _mismatch = checks.report_mismatch(
        f"{RESULTS}/report/fingerprint.txt", REPORT_FINGERPRINT, STUDY
    )
    if _mismatch:
        checks.config_error_exit(_mismatch)
config["_report"] = {
    "config_files": ", ".join(
        ["config/config.yaml"]
        + [f"overlaid by {checks.relative_path(path)}" for path in workflow.overwrite_configfiles]
    ),
    "fingerprint": REPORT_FINGERPRINT,
}


rule summary:
    input:
        optima=rules.optimize.output.json,
        comparison=rules.optimize.output.comparison,
        verdicts=rules.convergence.output.verdict_json,
        sensitivity=rules.sensitivity.output.table,
        stochastic=rules.aggregate.output.stochastic,
        statistics=rules.aggregate.output.statistics,
        verification=rules.verification.output.table if VERIFY_LEVELS else [],
    output:
        rst=f"{RESULTS}/report/summary.rst",
        # Included by every figure's caption (workflow/report/*.rst): the config it came from.
        provenance=f"{RESULTS}/report/provenance.rst",
        # The config fingerprint the study was made with (the report refuses another).
        fingerprint=f"{RESULTS}/report/fingerprint.txt",
        html=report(
            f"{RESULTS}/report/summary.html", caption="../report/summary.rst", category="Summary"
        ),
    params:
        # The sections the provenance paragraph describes (the config files' names come
        # from config["_report"], not a param), and the fingerprint of the whole config
        # the summary writes down (so that any change of it but the plots reruns it).
        config=script_config("summary.py"),
        fingerprint=REPORT_FINGERPRINT,
        source=script_source("summary.py"),
    log:
        f"{LOGS}/summary.log",
    benchmark:
        f"{RESULTS}/benchmarks/summary.tsv"
    threads: 1
    resources:
        mem_mb=memory_mb("post"),
        runtime=fixed_runtime("post"),
    conda:
        CONDA_ENV
    script:
        "../scripts/summary.py"

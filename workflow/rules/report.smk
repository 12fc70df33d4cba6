# The report's front page (`snakemake all --report report.html`): the optima, the
# comparison with the paper, the convergence verdicts and the Sobol' indices as tables
# (drillsim.report), written to results/report/summary.rst, which the front page
# (workflow/report/workflow.rst) and the caption of results/report/summary.html include;
# results/report/provenance.rst, the config the results come from, is included by every
# figure's caption.

REPORT_SOURCE = study.source_fingerprint(include=("report.py",))

# Where the results come from: the config files of this run (as given) and the
# fingerprint of the merged, validated config.
REPORT_PROVENANCE = study.canonical_json({
    "config files": ", ".join(["config/config.yaml"]
                              + [f"overlaid by {study.relative_path(path)}"
                                 for path in workflow.overwrite_configfiles]),
    "config fingerprint (sha256 of the merged config)": study.fingerprint(dict(config)),
})


rule summary:
    input:
        optima=rules.optimize.output.json,
        comparison=rules.optimize.output.comparison,
        verdicts=rules.convergence.output.verdict_json,
        sensitivity=rules.sensitivity.output.table,
        stochastic=rules.aggregate.output.stochastic,
    output:
        rst="results/report/summary.rst",
        # Included by every figure's caption (workflow/report/*.rst): the config it came from.
        provenance="results/report/provenance.rst",
        html=report("results/report/summary.html", caption="../report/summary.rst", category="Summary"),
    params:
        provenance=REPORT_PROVENANCE,
        source=REPORT_SOURCE,
    log:
        "logs/summary.log",
    script:
        "../scripts/summary.py"

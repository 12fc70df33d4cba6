# Efficiency, deterministic and robust optima (paper section 4), their intervals widened by
# the numerical error the verification measured, and the comparison with the paper's
# reported numbers.


rule optimize:
    input:
        deterministic=rules.aggregate.output.deterministic,
        statistics=rules.aggregate.output.statistics,
        stochastic=rules.aggregate.output.stochastic,
        # The numerical error of every interval (drillsim.analysis.budget): the
        # verification's totals at the convergence cells and the optima's.
        verification=f"{RESULTS}/verification/verification.csv" if VERIFY_LEVELS else [],
    output:
        intervals=f"{RESULTS}/maps/intervals.nc",
        json=f"{RESULTS}/optima.json",
        csv=f"{RESULTS}/optima.csv",
        md=f"{RESULTS}/optima.md",
        comparison=f"{RESULTS}/comparison.csv",
        comparison_md=f"{RESULTS}/comparison.md",
    params:
        config=script_config("optimize.py"),
        source=script_source("optimize.py"),
    log:
        f"{LOGS}/optimize.log",
    benchmark:
        f"{RESULTS}/benchmarks/optimize.tsv"
    threads: 1
    resources:
        mem_mb=memory_mb("post"),
        runtime=fixed_runtime("post"),
    conda:
        CONDA_ENV
    script:
        "../scripts/optimize.py"

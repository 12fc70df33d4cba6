# Monte Carlo convergence of the ROP at the robust optimum and the configured cells (with
# the collocation design, the convergence in the level: the statistics map says it).


rule convergence:
    input:
        stochastic=rules.aggregate.output.stochastic,
        statistics=rules.aggregate.output.statistics,
        optima=rules.optimize.output.json,
    output:
        dataset=f"{RESULTS}/convergence/convergence.nc",
        curves=f"{RESULTS}/convergence/convergence.csv",
        verdict=f"{RESULTS}/convergence/verdict.csv",
        verdict_json=f"{RESULTS}/convergence/verdict.json",
    params:
        config=script_config("convergence.py"),
        source=script_source("convergence.py"),
    log:
        f"{LOGS}/convergence.log",
    benchmark:
        f"{RESULTS}/benchmarks/convergence.tsv"
    threads: 1
    resources:
        mem_mb=memory_mb("post"),
        runtime=fixed_runtime("post"),
    conda:
        CONDA_ENV
    script:
        "../scripts/convergence.py"

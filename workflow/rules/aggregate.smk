# Per-cell files -> maps on (V0, Omega[, realization]) and Monte Carlo statistics per cell.


rule aggregate:
    input:
        nominal=nominal_files(),
        blocks=block_files(),
        fallback=fallback_files(),
    output:
        deterministic=f"{RESULTS}/maps/deterministic.nc",
        stochastic=f"{RESULTS}/maps/stochastic.nc",
        statistics=f"{RESULTS}/maps/statistics.nc",
    params:
        config=script_config("aggregate.py"),
        source=script_source("aggregate.py"),
    log:
        f"{LOGS}/aggregate.log",
    benchmark:
        f"{RESULTS}/benchmarks/aggregate.tsv"
    threads: 1
    resources:
        mem_mb=memory_mb("aggregate"),
        runtime=fixed_runtime("aggregate"),
    conda:
        CONDA_ENV
    script:
        "../scripts/aggregate.py"

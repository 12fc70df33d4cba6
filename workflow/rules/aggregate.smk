# Per-cell files -> maps on (V0, Omega[, realization]) and Monte Carlo statistics per cell.


rule aggregate:
    input:
        nominal=nominal_files(),
        blocks=block_files(),
    output:
        deterministic="results/maps/deterministic.nc",
        stochastic="results/maps/stochastic.nc",
        statistics="results/maps/statistics.nc",
    params:
        analysis=analysis_params(),
        source=script_source("aggregate.py"),
    log:
        "logs/aggregate.log",
    benchmark:
        "results/benchmarks/aggregate.tsv"
    threads: 1
    resources:
        mem_mb=memory_mb("aggregate"),
        runtime=fixed_runtime("aggregate"),
    conda:
        CONDA_ENV
    script:
        "../scripts/aggregate.py"

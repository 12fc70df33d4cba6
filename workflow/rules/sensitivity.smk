# Global sensitivity: Sobol' indices of rop, efficiency and max von Mises stress with
# respect to alpha_BR, Gamma_BR, mu_BR per cell of the rop grid, from a polynomial chaos
# expansion fitted on the realisations of results/maps/stochastic.nc (drillsim.analysis.sensitivity).
# No simulation: changing the sensitivity section reruns this rule and its figure only.


rule sensitivity:
    input:
        stochastic=rules.aggregate.output.stochastic,
    output:
        dataset=f"{RESULTS}/maps/sensitivity.nc",
        table=f"{RESULTS}/sensitivity.csv",
        table_md=f"{RESULTS}/sensitivity.md",
    params:
        # The laws (the basis of the expansion) and the settings (its degree).
        config=script_config("sensitivity.py"),
        source=script_source("sensitivity.py"),
    log:
        f"{LOGS}/sensitivity.log",
    benchmark:
        f"{RESULTS}/benchmarks/sensitivity.tsv"
    threads: 1
    resources:
        mem_mb=memory_mb("post"),
        runtime=fixed_runtime("post"),
    conda:
        CONDA_ENV
    script:
        "../scripts/sensitivity.py"

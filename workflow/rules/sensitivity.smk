# Global sensitivity: Sobol' indices of rop, efficiency and max von Mises stress with
# respect to alpha_BR, Gamma_BR, mu_BR per cell of the rop grid, from a polynomial chaos
# expansion fitted on the realisations of results/maps/stochastic.nc (drillsim.sensitivity).
# No simulation: changing the sensitivity section reruns this rule and its figure only.

SENSITIVITY_SOURCE = study.source_fingerprint(include=study.SENSITIVITY_MODULES)


rule sensitivity:
    input:
        stochastic=rules.aggregate.output.stochastic,
    output:
        dataset="results/maps/sensitivity.nc",
        table="results/sensitivity.csv",
        table_md="results/sensitivity.md",
    params:
        # The laws are the basis of the expansion; the settings choose its degree.
        uncertainty=study.canonical_json(study.uncertainty_section(config)),
        settings=study.canonical_json(config.get("sensitivity") or {}),
        source=SENSITIVITY_SOURCE,
    log:
        "logs/sensitivity.log",
    script:
        "../scripts/sensitivity.py"

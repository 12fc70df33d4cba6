"""Snakemake script of rule `aggregate`: cell files -> deterministic, stochastic and
statistics maps (drillsim.study)."""

from drillsim import study
from drillsim.io import write_dataset_atomic

with study.job_log(snakemake.log[0]):
    plan = study.StudyPlan.from_config(snakemake.config)
    nominal = {cell: study.nominal_path(cell) for cell in plan.nominal_cells}
    deterministic = study.deterministic_map(nominal, plan.efficiency_window.cells,
                                            plan.rop_window.cells, plan.uts)
    write_dataset_atomic(deterministic, snakemake.output.deterministic)
    stochastic = study.stochastic_map(snakemake.input.blocks)
    write_dataset_atomic(stochastic, snakemake.output.stochastic)
    statistics = study.statistics_map(stochastic, plan.uts, plan.confidence)
    write_dataset_atomic(statistics, snakemake.output.statistics)
    print(f"deterministic map {dict(deterministic.sizes)}, stochastic map "
          f"{dict(stochastic.sizes)}, {int(statistics['n_failed'].sum())} failed realisations")

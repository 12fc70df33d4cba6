"""drillsim.pipeline.tables: the optima of the maps and their tables."""

import json

from drillsim.io import atomic
from drillsim.pipeline import aggregation, tables


def test_optima_respect_the_stress_limit(written_cells, tmp_path):
    plan, nominal, blocks = written_cells
    det = aggregation.deterministic_map(
        nominal, plan.efficiency_window.cells, plan.rop_window.cells, plan.uts
    )
    stats = aggregation.statistics_map(aggregation.stochastic_map(blocks), plan.uts)
    optima = tables.find_optima(det, stats, plan)
    deterministic = optima["deterministic_rop_optimum"]
    assert (deterministic["V0_m_per_h"], deterministic["Omega_rpm"]) == (40, 45)  # (40, 70) breaks
    robust = optima["robust_rop_optimum"]
    assert (robust["optimum"]["V0_m_per_h"], robust["optimum"]["Omega_rpm"]) == (40, 70)
    assert optima["efficiency_optimum"]["feasible"]
    rows = tables.optima_rows(optima)
    assert [r["optimum"] for r in rows] == [
        "efficiency_optimum",
        "deterministic_rop_optimum",
        "robust_rop_optimum",
    ]
    comparison = tables.comparison_rows(optima)
    assert len(comparison) == 9
    tables.write_table(rows, tables.OPTIMA_FIELDS, tmp_path / "o.csv", tmp_path / "o.md")
    assert (tmp_path / "o.md").read_text().count("\n") == 2 + len(rows)
    atomic.write_json_atomic(optima, tmp_path / "o.json")
    assert json.loads((tmp_path / "o.json").read_text())["settings"]["p_risk"] == 0.1

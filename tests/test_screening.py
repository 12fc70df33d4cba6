"""The screening of the open choices (issue 10): end to end on a reduced case, and the
tables of docs/reproduction.md are the command's output.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from drillsim.analysis.screening import HYPOTHESES, markdown_table, ranking, screen

ROOT = Path(__file__).resolve().parents[1]


def test_reduced_screening_end_to_end():
    chosen = [h for h in HYPOTHESES if h.name in ("baseline", "straight", "literal_straight")]
    rows = screen(
        chosen,
        [(35.0, 60.0)],
        0.15,
        model_base={"n_elements": 20, "reduced_basis": {"n_modes": 12}},
    )
    assert [r["hypothesis"] for r in rows] == ["baseline", "straight", "literal_straight"]
    by_name = {r["hypothesis"]: r for r in rows}
    assert all(r["status"] == 0 for r in rows)
    # The straight starts fall onto the wall; the resting pipe does not bounce.
    assert by_name["baseline"]["n_impacts"] == 0
    assert by_name["straight"]["n_impacts"] > 0
    # The literal strains change the dynamics of the straight start (and nothing else).
    assert by_name["literal_straight"]["rop_m_per_h"] != by_name["straight"]["rop_m_per_h"]
    table = markdown_table(rows)
    assert table.count("\n") == 1 + len(rows)
    assert "deterministic rop optimum" in table
    assert set(ranking(rows)) == {"baseline", "straight", "literal_straight"}


def test_screening_command_runs_and_writes_json(tmp_path):
    out = tmp_path / "screening.json"
    script = ROOT / "benchmarks" / "screen_paper_regime.py"
    result = subprocess.run(
        [sys.executable, str(script), "--tf", "0.02", "--only", "baseline", "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(out.read_text())
    assert len(data["full"]) == 4 and data["ranking_full"] == ["baseline"]


def test_documented_tables_are_the_command_output():
    data_path = ROOT / "docs" / "data" / "screening.json"
    if not data_path.exists():
        pytest.fail("docs/data/screening.json missing: run benchmarks/screen_paper_regime.py")
    data = json.loads(data_path.read_text())
    text = (ROOT / "docs" / "reproduction.md").read_text()
    for key in ("full", "cheap"):
        if key not in data:
            continue
        block = re.search(
            rf"<!-- screening:{key}:begin -->\n(.*?)\n<!-- screening:{key}:end -->", text, re.S
        )
        assert block is not None, key
        assert block.group(1) == markdown_table(data[key]), key
    # Every regime of the table closes its energy audit.
    for row in data["full"]:
        if row["status"] == 0:
            assert abs(row["energy_residual_relative"]) <= 0.01, row

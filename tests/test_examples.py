"""The runnable examples of docs/examples run and give their documented numbers."""

import importlib.util
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "docs" / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_nominal_point_example(capsys):
    summary = load("ex01_nominal_point").main(0.3)
    out = capsys.readouterr().out
    assert "0.0587" in out and "bending" in out  # first bending frequency, Hz
    assert "424 of 501 nodes on the wall" in out
    assert abs(summary["energy_residual"]) < 1e-3
    # The start transient: the string shortens before the bit drills at V0 = 20 m/h.
    assert 0.0 < summary["rop_m_per_h"] < 20.0
    assert summary["max_von_mises_x_m"] == 0.0  # the drive clamp (a recovered nodal stress)
    assert summary["max_von_mises_mpa"] < 650.0

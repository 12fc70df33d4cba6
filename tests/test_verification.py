"""Discretisation error estimates and verdicts (drillsim.analysis.verification)."""

import math

import numpy as np
import pytest

from drillsim.analysis.verification import (
    CONVERGED,
    NOT_CONVERGED,
    UNRESOLVED,
    Difference,
    combined,
    half_width,
    paired_difference,
    verdict,
)
from drillsim.pipeline.verification import Level, levels, model_section, reference


def test_paired_difference_leaves_out_failed_pairs():
    base = np.array([1.0, 2.0, np.nan, 4.0])
    level = np.array([1.1, 2.3, 3.0, np.nan])
    diff = paired_difference(base, level)
    assert diff.n == 2
    assert diff.mean == pytest.approx(0.2)
    assert diff.standard_error == pytest.approx(np.std([0.1, 0.3], ddof=1) / math.sqrt(2))
    assert paired_difference([1.0], [1.5]) == Difference(0.5, 0.0, 1)  # deterministic
    assert paired_difference([np.nan], [1.0]).n == 0


def test_verdict_widens_the_error_by_its_own_interval():
    assert verdict(Difference(0.5, 0.0, 1), 1.0) == CONVERGED
    assert verdict(Difference(1.5, 0.0, 1), 1.0) == NOT_CONVERGED
    assert verdict(Difference(0.5, 0.4, 4), 1.0) == UNRESOLVED  # 0.5 + 1.96·0.4 > 1
    assert verdict(Difference(3.0, 0.4, 4), 1.0) == NOT_CONVERGED  # 3 − 0.78 > 1
    assert verdict(Difference(-0.2, 0.1, 4), 1.0) == CONVERGED  # the size counts
    assert verdict(Difference(math.nan, math.nan, 0), 1.0) == UNRESOLVED


def test_combined_error_adds_sizes_and_standard_errors_in_quadrature():
    total = combined([Difference(-1.0, 0.3, 4), Difference(2.0, 0.4, 3)])
    assert total == Difference(3.0, 0.5, 3)


def test_half_width_is_the_student_interval():
    samples = np.array([1.0, 2.0, 3.0, 4.0])
    expected = 3.182446305284263 * np.std(samples, ddof=1) / 2.0  # t(0.975, 3)
    assert half_width(samples) == pytest.approx(expected)


def test_levels_and_their_models():
    config = {"model": {"n_elements": 40, "reduced_basis": {"n_modes": 12}}}
    found = levels(config)
    assert [lv.name for lv in found] == [
        "step~0.0625",
        "step~0.25",
        "basis~2",
        "mesh~0.5",
        "mesh~2",
        "window~1",
    ]
    assert reference("step_tolerance", found) == Level("step_tolerance", 0.0625)
    assert reference("window", found) == Level("window", 1.0)
    assert not Level("window", 1.0).needs_model
    assert Level("window", 1.0).window_option(False, "n.nc") == "--window-from n.nc --later-window"
    assert Level("mesh", 2.0).window_option(True, "n.nc") == "--window-from n.nc"
    assert Level("mesh", 2.0).window_option(False, "n.nc") == ""
    assert reference("mesh", found) == Level("mesh", 2.0)
    richer = model_section(config, Level("reduced_basis", 2.0))
    assert richer["reduced_basis"]["n_modes"] == 24
    assert richer["reduced_basis"]["axial_torsional_cutoff_hz"] == 320.0
    assert model_section(config, Level("mesh", 0.5))["n_elements"] == 20
    assert levels({"verification": {"enabled": False}}) == []

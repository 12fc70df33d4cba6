"""The analysis window that reaches stationarity (issue 28, items 1–3).

The stopping rule of ``simulation.window: stationary`` (drillsim.dynamics.segments), the
window a cell's runs share (drillsim.uq.montecarlo.cell_window) and the accuracy rule whose
bounds it applies (drillsim.config.accuracy).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from drillsim.config import ConfigError, ModelParameters, SimulationSettings
from drillsim.config.accuracy import AccuracyRule
from drillsim.dynamics.operating_point import step_control
from drillsim.dynamics.records import R_STATIONARY, RUN
from drillsim.dynamics.segments import (
    SG_COUNT,
    SG_MAX_BIT_SPEED,
    SG_MIN_BIT_SPEED,
    SG_P_IN,
    SG_P_OUT,
    SG_ROP,
    SG_STRESS,
    SG_WEIGHT,
    hann_weight,
    segment_begins,
    segment_ends,
    segment_keeps_bit_speed,
    segment_state,
)
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, MPA, RPM
from drillsim.uq.montecarlo import CellWindow, cell_window, run_cell


# ------------------------------------------------------------------ the accuracy rule
def test_accuracy_bound_is_the_rule():
    rule = AccuracyRule(0.01, 0.5, 0.5 * M_PER_H, 0.01, 5e6)
    # rop 25 m/h: 1 % is 0.25 m/h, half the resolution 0.25 m/h.
    assert rule.bound("rop", 25 * M_PER_H) == pytest.approx(0.25 * M_PER_H)
    # rop 10 m/h: the 1 % part (0.1 m/h) is below half the resolution.
    assert rule.bound("rop", 10 * M_PER_H) == pytest.approx(0.1 * M_PER_H)
    # a tiny Monte Carlo half-width does not tighten the bound below half the resolution
    assert rule.bound("efficiency", 0.9, 1e-6) == pytest.approx(0.005)
    # the 1 % part caps it: 0.3 % at an efficiency of 0.3
    assert rule.bound("efficiency", 0.3, 0.004) == pytest.approx(0.003)
    # a wide half-width loosens it (half of it above half the resolution), up to 1 %
    assert rule.bound("efficiency", 0.9, 0.016) == pytest.approx(0.008)
    assert rule.bound("efficiency", 0.9, 0.04) == pytest.approx(0.009)
    # the stress: 1 % of 50 MPa is below half its 5 MPa resolution
    assert rule.bound("max_von_mises", 50 * MPA) == pytest.approx(0.5 * MPA)
    # an observable the study does not rule: the Monte Carlo part, else 1 %
    assert rule.bound("max_wall_force", 1e5, 10.0) == pytest.approx(5.0)
    assert rule.bound("max_wall_force", 1e5) == pytest.approx(1e3)


def test_accuracy_rule_reads_its_keys():
    config = {
        "study": {"rop_resolution_m_per_h": 1.0, "stress_resolution_pa": "2e6"},
        "verification": {"rel_tol": 0.02},
    }
    rule = AccuracyRule.from_config(config)
    assert rule.rel_tol == 0.02
    assert rule.rop_resolution == pytest.approx(M_PER_H)
    assert rule.stress_resolution == 2e6
    assert rule.efficiency_resolution == 0.01  # the schema's default
    with pytest.raises(ConfigError, match="study.efficiency_resolution"):
        AccuracyRule.from_config({"study": {"efficiency_resolution": float("nan")}})


# ------------------------------------------------------------------ settings
@pytest.mark.parametrize(
    "settings, key",
    [
        ({"window": "stationary"}, "window_length: must be > 0"),
        ({"window_length": 0.0123, "t_final": 1.0}, "window_length: must be a multiple"),
        ({"window_length": 0.1, "t_start": 0.0123, "t_final": 1.0}, "t_start: must be a multiple"),
        (
            {"window": "stationary", "window_length": 0.3, "t_start": 0.1, "t_final": 1.05},
            "t_final: t_final - t_start must be a multiple of window_length",
        ),
        (
            {"window": "stationary", "window_length": 0.5, "t_start": 0.5, "t_final": 1.0},
            "at least two",
        ),
    ],
)
def test_window_settings_are_checked(settings, key):
    with pytest.raises(ConfigError, match=key):
        SimulationSettings.from_dict(settings)


# ------------------------------------------------------------------ the test itself
def _segment(control, rop, efficiency, stress, speeds, segment, run, t):
    """Feed one synthetic segment of ``control.window_length`` and close it."""
    segment[SG_WEIGHT] = 0.5 * control.window_length
    segment[SG_ROP] = rop * segment[SG_WEIGHT]
    segment[SG_P_IN] = 1000.0
    segment[SG_P_OUT] = 1000.0 * efficiency
    segment[SG_STRESS] = stress
    for speed in speeds:
        segment_keeps_bit_speed(speed, segment)
    return segment_ends(control, t, segment, run, 6.0)


def test_stationarity_test_on_synthetic_segments():
    control = step_control(
        SimulationSettings(window_length=0.05, t_final=1.0), AccuracyRule.from_config()
    )
    run, segment = np.zeros(len(RUN)), segment_state()
    segment_begins(control, 0.0, segment)
    rop = 25 * M_PER_H
    feed = lambda *a: _segment(control, *a, segment, run, 0.0)  # noqa: E731
    assert not feed(rop, 0.30, 50e6, [5.0, 7.0])  # the first segment: nothing to compare
    assert segment[SG_COUNT] == 1
    # within 1 %: rop 0.5 %, efficiency 0.5 %, stress 0.5 %, bit speed range steady
    assert feed(rop * 1.005, 0.3015, 50.25e6, [5.0, 7.0])
    assert run[R_STATIONARY] == 1.0
    # the efficiency 2 % off
    assert not feed(rop * 1.005, 0.3075, 50.25e6, [5.0, 7.0])
    assert run[R_STATIONARY] == 0.0
    assert feed(rop * 1.005, 0.3075, 50.25e6, [5.0, 7.0])
    # a growing torsional oscillation: range 2 -> 2.5 rad/s, rop and efficiency steady
    assert not feed(rop * 1.005, 0.3075, 50.25e6, [4.75, 7.25])
    # a decaying one is no trend against stationarity
    assert feed(rop * 1.005, 0.3075, 50.25e6, [5.5, 6.5])
    # a bit turning steadily (range at round-off) does not count as growing
    assert segment[SG_MAX_BIT_SPEED] == -np.inf and segment[SG_MIN_BIT_SPEED] == np.inf
    feed(rop, 0.3075, 50.25e6, [6.0, 6.0 + 1e-12])
    assert feed(rop, 0.3075, 50.25e6, [6.0, 6.0 + 5e-12])


def test_hann_weighted_mean_of_a_limit_cycle():
    """The window means' estimator: a signal 1 + sin(2π f t) at the stick-slip frequency
    (7.86 Hz) over windows of 2 s starting anywhere (15.7 cycles): the plain trapezoid
    mean is off by up to 1/(π f T) ≈ 2 %, the Hann-weighted one by ≈ (f T)⁻³."""
    f, length = 7.86, 2.0
    plain, weighted = [], []
    for start in np.linspace(2.0, 2.2, 21):
        t = np.linspace(start, start + length, 2001)
        y = 1.0 + np.sin(2 * np.pi * f * t)
        w = hann_weight(t, start, length)
        plain.append(np.trapezoid(y, t) / length)
        weighted.append(np.trapezoid(w * y, t) / np.trapezoid(w, t))
    assert max(abs(np.array(plain) - 1.0)) > 0.5 / (np.pi * f * length)
    assert max(abs(np.array(weighted) - 1.0)) < 2.0 / (f * length) ** 3


# ------------------------------------------------------------------ the sliding window
@pytest.fixture(scope="module")
def small_model():
    return build_model(
        ModelParameters.from_dict(
            {
                "n_elements": 40,
                "reduced_basis": {"n_modes": 20, "axial_torsional_cutoff_hz": None},
            }
        )
    )


SLIDING = SimulationSettings(
    t_final=0.2,
    t_start=0.05,
    window="stationary",
    window_length=0.05,
    window_weight="hann",
    output_stride=25,
)


@pytest.fixture(scope="module")
def sliding_run(small_model):
    return simulate(small_model, 25 * M_PER_H, 57.5 * RPM, SLIDING, progress=False)


def test_sliding_window_equals_a_fixed_window_run(small_model, sliding_run):
    """A run stopped by the rule (or at its cap) gives, over its last window, the numbers of
    a run with that window fixed: every realisation of a cell can share it."""
    start, end = float(sliding_run.window_start[0]), float(sliding_run.t_reached[0])
    assert end - start == pytest.approx(SLIDING.window_length)
    assert int(sliding_run.n_segments[0]) == round((end - SLIDING.t_start) / 0.05)
    fixed = dataclasses.replace(
        SLIDING, window="fixed", window_length=0.0, t_start=start, t_final=end
    )
    again = simulate(small_model, 25 * M_PER_H, 57.5 * RPM, fixed, progress=False)
    for name in (
        "rop",
        "efficiency",
        "max_von_mises",
        "max_von_mises_t",
        "max_wall_force",
        "max_line_load",
        "mean_wall_force",
        "stick_slip_severity",
        "stuck_fraction",
        "lateral_velocity_rms",
        "mechanical_specific_energy",
        "n_impacts",
        "energy_residual",
    ):
        np.testing.assert_allclose(
            getattr(sliding_run, name), getattr(again, name), rtol=1e-12, atol=0, err_msg=name
        )
    assert math.isnan(again.stationary[0])  # one window, nothing compared


def test_sliding_window_stops_when_stationary(small_model):
    """A loose rule (rel_tol 50 %) stops the run at the first comparison; the observables
    are those of its second window."""
    loose = AccuracyRule(0.5, 0.5, 1.0, 1.0, 1e9)
    later = dataclasses.replace(SLIDING, t_start=0.2, t_final=0.35)  # past the start-up
    result = simulate(small_model, 25 * M_PER_H, 57.5 * RPM, later, progress=False, accuracy=loose)
    assert result.stationary[0] == 1.0
    assert result.t_reached[0] == pytest.approx(later.t_start + 2 * later.window_length)
    assert result.window_start[0] == pytest.approx(later.t_start + later.window_length)
    # the default rule does not call that stationary (the efficiency moved by 8 points)
    strict = simulate(small_model, 25 * M_PER_H, 57.5 * RPM, later, progress=False)
    assert strict.stationary[0] == 0.0 and strict.t_reached[0] == pytest.approx(0.35)
    # the time series stop where the run did
    times = result.times
    assert np.isnan(result.series["bit_velocity"][0][times > result.t_reached[0] + 1e-9]).all()
    assert np.isfinite(result.series["bit_velocity"][0][times <= result.t_reached[0] + 1e-9]).all()


def test_cells_share_the_nominal_window(small_model, sliding_run, tmp_path):
    """A block run over the window read from its cell's nominal file, and the window check's
    later window."""
    path = tmp_path / "nominal.nc"
    config = {"simulation": SLIDING.to_dict()}
    nominal = run_cell(small_model, config, 25 * M_PER_H, 57.5 * RPM)
    nominal.to_netcdf(path)
    window = cell_window(str(path))
    assert window == CellWindow(float(sliding_run.window_start[0]), float(sliding_run.t_reached[0]))
    assert window.later() == CellWindow(window.end, window.end + SLIDING.window_length)
    block = run_cell(
        small_model, config, 25 * M_PER_H, 57.5 * RPM, realizations=[0, 1], window=window
    )
    np.testing.assert_allclose(block["window_start"].values, window.start)
    np.testing.assert_allclose(block["t_reached"].values, window.end)
    assert np.isnan(block["stationary"].values).all()

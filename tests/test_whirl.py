"""The whirl ratio of an orbit (drillsim.dynamics.whirl): analytic orbits (issue 27)."""

import numpy as np
import pytest

from drillsim.dynamics.whirl import station_whirl_ratios, whirl_ratio

GAP = 0.015  # m
OMEGA = 2 * np.pi  # rad/s, 60 rpm
TIMES = np.arange(0.0, 2.0 + 1e-12, 0.005)  # the default output grid: 5 ms


def orbit(rate, radius=GAP, centre=(0.0, 0.0)):
    """(v, w) of a circular orbit at ``rate`` rad/s, shape (1, n_times, 1)."""
    phase = rate * TIMES - np.pi / 2
    v = centre[0] + radius * np.cos(phase)
    w = centre[1] + radius * np.sin(phase)
    return v[None, :, None], w[None, :, None]


def ratios(v, w, t_start=0.0, t_reached=2.0):
    return station_whirl_ratios(TIMES, v, w, OMEGA, t_start, np.array([t_reached]), 0.5 * GAP)


@pytest.mark.parametrize("rate", [1.0, -3.0, 0.25, -7.5])
def test_a_circular_orbit_whirls_at_its_rate_over_omega(rate):
    # Forward synchronous whirl is 1, backward rolling negative (R_ext / (R_bh - R_ext)
    # = 0.08 / 0.015 ≈ 5.3 for the default string: still below half a turn per 5 ms
    # sample up to |W| = 50 at 60 rpm).
    v, w = orbit(rate * OMEGA)
    assert ratios(v, w)[0, 0] == pytest.approx(rate, rel=1e-9)


def test_a_pipe_lying_on_the_wall_does_not_whirl():
    # Resting at the bottom (w = -gap) with a micrometre of jitter: no orbit.
    rng = np.random.default_rng(1)
    v = 1e-6 * rng.standard_normal(TIMES.size)[None, :, None]
    w = (-GAP + 1e-6 * rng.standard_normal(TIMES.size))[None, :, None]
    assert abs(ratios(v, w)[0, 0]) < 1e-4


def test_near_the_axis_the_angle_does_not_count():
    # A centred string (the straight start before it falls) circling within 1 % of the
    # gap: its angle means nothing and is left out.
    v, w = orbit(4.0 * OMEGA, radius=0.01 * GAP)
    assert ratios(v, w)[0, 0] == 0.0


def test_only_the_window_counts():
    # Whirling forward until t = 1 s, resting after: over [1, 2] s no whirl; a failed
    # run's window ends at its failure.
    v, w = orbit(OMEGA)
    after = TIMES > 1.0
    v[0, after, 0], w[0, after, 0] = v[0, ~after, 0][-1], w[0, ~after, 0][-1]
    assert ratios(v, w, t_start=1.0)[0, 0] == pytest.approx(0.0, abs=1e-12)
    assert ratios(v, w, t_reached=1.0)[0, 0] == pytest.approx(1.0, rel=1e-9)
    assert np.isnan(ratios(v, w, t_start=2.5, t_reached=2.0)[0, 0])


def test_the_index_is_the_station_of_largest_magnitude_with_its_sign():
    ratios_by_station = np.array([[0.2, -3.0, 1.0], [np.nan, 0.5, np.nan], [np.nan] * 3])
    picked = whirl_ratio(ratios_by_station)
    assert picked[:2].tolist() == [-3.0, 0.5] and np.isnan(picked[2])

"""Whirl: how the string's cross-section orbits the hole axis (a drilling index).

At a station the lateral displacement (v, w) (horizontal y, vertical z up) has the orbit
angle φ = atan2(w, v) about the hole axis. The rotation Ω turns the string about +x, from
+y towards +z, so φ growing is *forward* whirl, φ falling *backward* whirl (the section
rolling along the wall against the rotation), a still φ no whirl (the pipe lying on the
wall, sliding as it turns). The whirl ratio of a station is the orbit's mean angular speed
over the analysis window in units of Ω,

    W = Σ_k wrap(φ_{k+1} − φ_k) / (Ω (t_end − t_start)),

over the consecutive output samples of the window (the decimated series, every
``output_stride`` steps) at which the section is at least ``whirl_offset`` × gap off the
axis, where its angle means something; ``wrap`` takes the shortest turn, (−π, π], so an
orbit faster than half a turn per output interval is not resolved. W = 1 is forward
synchronous whirl, a negative W backward whirl. The drilling index ``whirl_ratio`` of a
realisation is the station's W of largest magnitude, with its sign.
"""

from __future__ import annotations

import numpy as np


def station_whirl_ratios(
    times: np.ndarray,
    lateral_v: np.ndarray,
    lateral_w: np.ndarray,
    drive_speed: float,
    t_start: float,
    t_reached: np.ndarray,
    min_offset: float,
) -> np.ndarray:
    """The whirl ratio W of each realisation at each station.

    Parameters
    ----------
    times : array, shape (n_times,)
        Output times, s.
    lateral_v, lateral_w : array, shape (B, n_times, n_stations)
        Lateral displacements at the stations, m.
    drive_speed : float
        Ω, rad/s (> 0).
    t_start : float
        Start of the analysis window, s.
    t_reached : array, shape (B,)
        End of each realisation's window (t_final, or its failure time), s.
    min_offset : float
        Smallest distance off the hole axis, m, at which the orbit angle counts.

    Returns
    -------
    array, shape (B, n_stations)
        W (1); NaN for a realisation whose window holds fewer than two samples.
    """
    times = np.asarray(times, dtype=float)
    v, w = np.asarray(lateral_v, dtype=float), np.asarray(lateral_w, dtype=float)
    in_window = (times[None, :] >= t_start) & (times[None, :] <= np.asarray(t_reached)[:, None])
    angle = np.arctan2(w, v)
    counted = in_window[:, :, None] & (np.hypot(v, w) >= min_offset)
    pair = counted[:, 1:] & counted[:, :-1]
    turn = np.angle(np.exp(1j * np.diff(angle, axis=1)))  # the shortest turn, (−π, π]
    turned = np.where(pair, turn, 0.0).sum(axis=1)
    first = np.where(in_window.any(axis=1), np.argmax(in_window, axis=1), 0)
    last = np.where(
        in_window.any(axis=1), in_window.shape[1] - 1 - np.argmax(in_window[:, ::-1], axis=1), 0
    )
    duration = times[last] - times[first]
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = turned / (drive_speed * duration[:, None])
    return np.where((duration > 0.0)[:, None], ratio, np.nan)


def whirl_ratio(station_ratios: np.ndarray) -> np.ndarray:
    """Per realisation the station's whirl ratio of largest magnitude, with its sign
    (NaN where every station's is NaN)."""
    ratios = np.asarray(station_ratios, dtype=float)
    magnitude = np.where(np.isfinite(ratios), np.abs(ratios), -1.0)
    pick = np.argmax(magnitude, axis=1)
    chosen = ratios[np.arange(ratios.shape[0]), pick]
    return np.where(np.isfinite(ratios).any(axis=1), chosen, np.nan)

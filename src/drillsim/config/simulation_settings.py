"""The ``simulation:`` section: time integration and output settings.

Defaults are the schema's (:func:`drillsim.config.schema_file.schema_default`); the schema
checks each key, the cross-field rules (``time_step <= t_final``, ...) are here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from drillsim.config.building import build_section, to_plain
from drillsim.config.schema_file import schema_default
from drillsim.config.validation import ConfigError, config_section


@dataclass(frozen=True)
class SimulationSettings:
    """Time integration and output settings.

    Their defaults and reasons:
    docs/model.md#choices-added-by-the-dynamics-all-in-simulation-or-model-of-the-config.

    Attributes
    ----------
    t_final : float
        End of the simulation and of the analysis window t_f, s (the simulation starts at
        t = 0). The default, 2 s, is the pipeline's default study's; the paper's 10 s is
        config/paper.yaml's.
    window : str
        ``"fixed"``: the analysis window is [t_start, t_final]. ``"stationary"``: the window
        slides by ``window_length`` from ``t_start`` and the run ends at the first segment
        boundary where the last two windows agree within the accuracy rule, ``t_final``
        being the cap (:mod:`drillsim.dynamics.segments`;
        docs/model.md#windows-that-reach-stationarity-simulationwindow-window_length).
    window_weight : str
        ``"uniform"``: the time means over the window (rop, efficiency, the drilling
        indices) are plain means, as the paper's eqs. 12–14 and 23; ``"hann"``: weighted by
        sin²(π (t − a)/T) over the window [a, a + T], the same long-time mean without the
        leakage of a window holding a non-integer number of stick-slip cycles
        (docs/model.md#windows-that-reach-stationarity-simulationwindow-window_length). Maxima are not weighted.
    window_length : float
        s: the sliding window's length (``stationary``) and that of the segments of the
        stationarity test from ``t_start`` (both; 0: no test, only with ``fixed``). A
        multiple of the output interval; with ``stationary``, t_final − t_start is a
        multiple of it, at least two.
    t_start : float
        Start of the analysis window, s (0 ≤ t_start < t_f): rop, efficiency, the largest
        stress and contact forces, impacts and the drilling indices are taken over
        [t_start, t_f], leaving the start-up transient out
        (docs/model.md#windows-that-reach-stationarity-simulationwindow-window_length); the energy audit covers the whole
        simulation.
    time_step : float
        Newmark time step Δt, s: the step of ``step_control: fixed``, the first step of
        ``adaptive``; the output grid is ``output_stride`` × ``time_step`` in both.
    step_control : str
        ``"adaptive"``: the step follows the local error of the Newmark displacement
        (:mod:`drillsim.dynamics.integrator`); ``"fixed"``: Δt = ``time_step``, halved where a
        step fails (at most ``max_halvings`` times).
    max_time_step, min_time_step : float
        Bounds of the adaptive step, s; a step that must go below ``min_time_step`` fails
        the run.
    step_tolerance : float
        Adaptive control: local displacement error per step, relative to the state scale
        gap √(ρAL) (the reduced size of a gap-sized deflection).
    energy_tolerance : float
        A converged step is rejected when it creates more energy than this fraction of the
        energy that flowed in the step (drive work, dissipation, bit work, change).
    iteration : str
        ``"newton"`` (consistent tangent of the wall, friction and bit forces) or
        ``"fixed_point"`` (the paper's iteration, nonlinear forces lagged).
    tolerance : float
        Convergence of the iteration: correction ≤ tolerance × step increment (or below
        1e-12 × the state scale).
    max_iterations : int
        Iteration cap per step; beyond it the step is retried smaller.
    max_halvings : int
        ``step_control: fixed``: how many times a step may be halved before the run ends
        with a failure status.
    tangent_refresh : int
        Newton: at most this many steps between rebuilds of the tangent (it is rebuilt
        sooner when the bit's contact with the rock changes, or when more nodes enter or
        leave the wall than ``tangent_update_rank`` allows).
    tangent_update_rank : int
        Newton: the largest rank of a low-rank update of the tangent and its inverse at a
        change of the contact set (4 per node; :mod:`drillsim.dynamics.contact_update`),
        followed at every iterate; 0: the tangent is rebuilt at every change instead (the
        third wave's).
    output_stride : int
        Time series every ``output_stride`` × ``time_step`` seconds.
    stations : tuple of float
        Positions x/L (0–1) where lateral displacement and contact force are recorded.
    stick_threshold : float
        The bit counts as stuck while it turns slower than this fraction of Ω (the
        fraction of time stuck, a drilling index;
        docs/model.md#observables-mechanicsobservablespy-dynamicsresultpy).
    whirl_offset : float
        The orbit angle of a station counts for the whirl ratio (a drilling index) while
        the section is at least this fraction of the gap off the hole axis
        (:mod:`drillsim.dynamics.whirl`).
    stress_points : str
        Where the largest von Mises stress is sought: ``"recovered"`` (element centres and
        nodes, nodal strains recovered from the centres: second-order in the mesh at the
        clamped drive, where the stress peaks) or ``"centres"`` (element centres only, the
        first waves': first-order there):
        docs/model.md#observables-mechanicsobservablespy-dynamicsresultpy.
    initial_velocity : str
        ``"rigid"``: the string starts moving rigidly with the drive (u̇ = V0, θ̇x = Ω);
        ``"rest"``: it starts at rest and the drive speeds up over ``drive_ramp_time``.
    drive_ramp_time : float
        τ, s: with ``initial_velocity: rest`` the drive velocity follows
        V0 (1 − cos(π t/τ))/2 (and Ω likewise) up to t = τ; must be 0 with ``rigid``.
    """

    t_final: float = schema_default("simulation.t_final")
    t_start: float = schema_default("simulation.t_start")
    window: str = schema_default("simulation.window")
    window_weight: str = schema_default("simulation.window_weight")
    window_length: float = schema_default("simulation.window_length")
    time_step: float = schema_default("simulation.time_step")
    step_control: str = schema_default("simulation.step_control")
    max_time_step: float = schema_default("simulation.max_time_step")
    min_time_step: float = schema_default("simulation.min_time_step")
    step_tolerance: float = schema_default("simulation.step_tolerance")
    energy_tolerance: float = schema_default("simulation.energy_tolerance")
    iteration: str = schema_default("simulation.iteration")
    tolerance: float = schema_default("simulation.tolerance")
    max_iterations: int = schema_default("simulation.max_iterations")
    max_halvings: int = schema_default("simulation.max_halvings")
    tangent_refresh: int = schema_default("simulation.tangent_refresh")
    tangent_update_rank: int = schema_default("simulation.tangent_update_rank")
    output_stride: int = schema_default("simulation.output_stride")
    stations: tuple[float, ...] = schema_default("simulation.stations")
    stress_points: str = schema_default("simulation.stress_points")
    stick_threshold: float = schema_default("simulation.stick_threshold")
    whirl_offset: float = schema_default("simulation.whirl_offset")
    initial_velocity: str = schema_default("simulation.initial_velocity")
    drive_ramp_time: float = schema_default("simulation.drive_ramp_time")

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any] | None, prefix: str = "simulation"
    ) -> SimulationSettings:
        """Build from the ``simulation:`` section of a config; missing keys take the defaults.

        The section is checked by the schema (:func:`config_section`), then by the
        cross-field rules below. Raises :class:`ConfigError` naming the key.
        """
        settings = build_section(
            cls, config_section({"simulation": data}, "simulation", prefix), prefix
        )
        if settings.min_time_step > settings.max_time_step:
            raise ConfigError(
                f"{prefix}.min_time_step: must not exceed {prefix}.max_time_step "
                f"({settings.max_time_step}), got {settings.min_time_step}"
            )
        if settings.initial_velocity == "rest" and settings.drive_ramp_time <= 0:
            raise ConfigError(
                f"{prefix}.drive_ramp_time: must be > 0 with initial_velocity: rest "
                f"(a drive jumping from rest to V0, Omega is an impulse), "
                f"got {settings.drive_ramp_time}"
            )
        if settings.initial_velocity == "rigid" and settings.drive_ramp_time != 0:
            raise ConfigError(
                f"{prefix}.drive_ramp_time: must be 0 with initial_velocity: rigid "
                f"(the string already moves with the drive), got {settings.drive_ramp_time}"
            )
        if settings.t_start >= settings.t_final:
            raise ConfigError(
                f"{prefix}.t_start: must be below {prefix}.t_final ({settings.t_final}), "
                f"got {settings.t_start}"
            )
        if settings.time_step > settings.t_final:
            raise ConfigError(
                f"{prefix}.time_step: must not exceed {prefix}.t_final "
                f"({settings.t_final}), got {settings.time_step}"
            )
        _check_window(settings, prefix)
        return settings

    @property
    def output_interval(self) -> float:
        """The output grid's spacing, ``output_stride`` × ``time_step``, s."""
        return self.output_stride * self.time_step

    def to_dict(self) -> dict[str, Any]:
        return to_plain(self)


def _multiple(value: float, unit: float) -> bool:
    """Whether value is a whole multiple of unit (to 1e-6 of a unit)."""
    return abs(value / unit - round(value / unit)) <= 1e-6


def _check_window(settings: SimulationSettings, prefix: str) -> None:
    """The stationarity test's segments lie on the output grid and fit the simulation."""
    length = settings.window_length
    if settings.window == "stationary" and length <= 0:
        raise ConfigError(
            f"{prefix}.window_length: must be > 0 with window: stationary (the length of the "
            f"sliding window), got {length}"
        )
    if length <= 0:
        return
    interval = settings.output_interval
    for key, value in (("window_length", length), ("t_start", settings.t_start)):
        if not _multiple(value, interval):
            raise ConfigError(
                f"{prefix}.{key}: must be a multiple of the output interval output_stride x "
                f"time_step = {interval:g} s with a window_length, got {value:g}"
            )
    span = settings.t_final - settings.t_start
    if settings.window == "stationary" and not (
        _multiple(span, length) and span >= 2 * length - 1e-9
    ):
        raise ConfigError(
            f"{prefix}.t_final: t_final - t_start must be a multiple of window_length "
            f"({length:g} s), at least two, with window: stationary (the cap of the sliding "
            f"window), got {span:g} s"
        )

"""Run the nonlinear dynamics of a drillstring at one operating point.

:func:`simulate` integrates one or several realisations of the bit-rock parameters at an
operating point (V0, Ω) over [0, t_f] and returns a :class:`SimulationResult`
(:mod:`drillsim.dynamics.result`: the rate of penetration (eq. 23), the drilling efficiency
(eqs. 12–14), the maximum von Mises stress over x and t (eq. 24), an energy audit, the
status and decimated time series per realisation). What the compiled loop is given comes
from :mod:`drillsim.dynamics.operating_point`; both modules' names are importable from here.
"""

from __future__ import annotations

import sys
import time as wallclock

import numpy as np

from drillsim.config import SimulationSettings
from drillsim.config.accuracy import AccuracyRule
from drillsim.dynamics.integrator import integrate_realisation
from drillsim.dynamics.operating_point import reduced_system, step_control
from drillsim.dynamics.records import (
    INTEGRALS,
    RUN,
    SERIES,
    STATION_SCALARS,
    STATION_SERIES,
)
from drillsim.dynamics.result import (
    STATUS_FAILED,
    STATUS_OK,
    SimulationResult,
    assemble_result,
)
from drillsim.model.build import DrillstringModel

__all__ = [
    "STATUS_FAILED",
    "STATUS_OK",
    "SimulationResult",
    "compile_kernels_once",
    "reduced_system",
    "simulate",
    "step_control",
    "warm_up",
]


_COMPILATION_ANNOUNCED = False


def compile_kernels_once() -> None:
    """If the kernel cache of these sources is empty, compile it now, saying so on stderr.

    The first use of a fresh install (or of edited kernel sources) compiles for about a
    minute; every later process loads the cache (≈ 0.4 s). Called by :func:`simulate`.
    """
    global _COMPILATION_ANNOUNCED
    from drillsim import KERNEL_CACHE_DIR
    from drillsim._kernel_cache import is_compiled

    if _COMPILATION_ANNOUNCED or is_compiled(KERNEL_CACHE_DIR):
        return
    _COMPILATION_ANNOUNCED = True
    print(
        "drillsim: compiling the kernels, once for these sources (about 1 min; cache "
        f"{KERNEL_CACHE_DIR or 'unwritable: in memory'}) ...",
        file=sys.stderr,
        flush=True,
    )
    print(f"drillsim: kernels compiled in {warm_up():.0f} s", file=sys.stderr, flush=True)


def warm_up() -> float:
    """Compile (or load from the kernel cache) the integrator on a 4-element model; s taken.

    The kernels' types do not depend on the model size, so this is the compilation every
    later run reuses (``drillsim model`` calls it, so pipeline jobs find the cache ready).
    """
    from drillsim.config import ModelParameters
    from drillsim.model.build import build_model

    started = wallclock.perf_counter()
    model = build_model(
        ModelParameters.from_dict({"n_elements": 4, "reduced_basis": {"n_modes": 4}})
    )
    simulate(
        model,
        0.01,
        6.0,
        SimulationSettings(t_final=1e-3, time_step=1e-4, output_stride=5),
        progress=False,
    )
    return wallclock.perf_counter() - started


def _validate_operating_point(drive_velocity, drive_speed, settings):
    for name, value in (
        ("V0", drive_velocity),
        ("Omega", drive_speed),
        ("t_final", settings.t_final),
    ):
        if not np.isfinite(value):
            raise ValueError(f"{name}: must be a finite number, got {value}")
        if value <= 0:
            raise ValueError(f"{name}: must be > 0, got {value}")
    if not 0.0 <= settings.t_start < settings.t_final:
        raise ValueError(
            f"t_start: must be in [0, t_final = {settings.t_final}), got {settings.t_start}"
        )


def _bit_rock_parameters(model: DrillstringModel, alpha, gamma, mu):
    """α_BR, Γ_BR, μ_BR per realisation (default: the model's nominal values), checked."""
    nominal = model.parameters.bit_rock
    alpha = np.atleast_1d(nominal.alpha if alpha is None else np.asarray(alpha, float))
    gamma = np.atleast_1d(nominal.gamma if gamma is None else np.asarray(gamma, float))
    mu = np.atleast_1d(nominal.mu if mu is None else np.asarray(mu, float))
    if not alpha.shape == gamma.shape == mu.shape:
        raise ValueError("alpha, gamma, mu: must have the same length")
    admissible = {
        "alpha": (alpha > 0.0, "> 0"),
        "gamma": (gamma >= 0.0, ">= 0"),
        "mu": ((mu >= 0.0) & (mu <= 1.0), "in [0, 1]"),
    }
    for name, values in (("alpha", alpha), ("gamma", gamma), ("mu", mu)):
        ok, bounds = admissible[name]
        bad = np.flatnonzero(~(np.isfinite(values) & ok))
        if bad.size:
            raise ValueError(
                f"{name}[{bad[0]}]: bit-rock parameter must be finite and {bounds}, "
                f"got {values[bad[0]]}"
            )
    return alpha, gamma, mu


def _integrate_batch(system, control, alpha, gamma, mu, n_basis, progress, threads):
    """Integrate every realisation of the batch; the kernel's output arrays of the batch.

    Returns ``(series, station_series, station_scalars, integrals, window, run)``, each
    with the realisation first (per realisation the layouts of
    :func:`drillsim.dynamics.records.empty_outputs`).
    """
    n_batch, n_out, n_st = alpha.size, control.n_out, system.station_nodes.size
    series = np.full((n_batch, len(SERIES), n_out), np.nan)
    station_series = np.full((n_batch, len(STATION_SERIES), n_out, n_st), np.nan)
    station_scalars = np.zeros((n_batch, len(STATION_SCALARS), n_st))
    integrals = np.zeros((n_batch, len(INTEGRALS)))
    window = np.zeros((n_batch, len(INTEGRALS)))
    run = np.zeros((n_batch, len(RUN)))
    q0 = np.zeros(n_basis)
    if threads < 1:
        raise ValueError(f"threads: must be >= 1, got {threads}")
    bar = _ProgressBar(n_batch) if progress else None
    if bar is not None:
        bar.update(0)  # shown at once: the compiled loop reports per realisation

    def integrate(b: int) -> None:
        integrate_realisation(
            system,
            control,
            float(alpha[b]),
            float(gamma[b]),
            float(mu[b]),
            q0,
            q0,
            series[b],
            station_series[b],
            station_scalars[b],
            integrals[b],
            window[b],
            run[b],
        )

    if threads == 1 or n_batch == 1:
        for b in range(n_batch):
            integrate(b)
            if bar is not None:
                bar.update(b + 1)
    else:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=threads) as pool:
            for done, _ in enumerate(pool.map(integrate, range(n_batch)), start=1):
                if bar is not None:
                    bar.update(done)
    if bar is not None:
        bar.close()
    return series, station_series, station_scalars, integrals, window, run


def simulate(
    model: DrillstringModel,
    drive_velocity: float,
    drive_speed: float,
    settings: SimulationSettings,
    alpha=None,
    gamma=None,
    mu=None,
    progress: bool | None = None,
    threads: int = 1,
    accuracy: AccuracyRule | None = None,
) -> SimulationResult:
    """Integrate the drillstring dynamics at (V0, Ω) for one or several realisations.

    Each realisation is integrated alone by the compiled
    :func:`drillsim.dynamics.integrator.integrate_realisation`, with its own steps, so realisation
    i gives the same numbers, bit for bit, whatever batch it is in (and whatever the
    number of threads).

    Parameters
    ----------
    model : DrillstringModel
    drive_velocity : float
        V0, imposed axial velocity at x = 0, m/s.
    drive_speed : float
        Ω, imposed rotation speed at x = 0, rad/s.
    settings : SimulationSettings
    alpha, gamma, mu : array_like, optional
        Bit-rock parameters per realisation: α_BR (s/m), Γ_BR (N), μ_BR. Default: the
        nominal values of the model parameters (one realisation).
    progress : bool, optional
        Show a progress bar (per realisation) on stderr; default: when stderr is a terminal.
    threads : int
        Realisations integrated at the same time (the compiled loop releases the GIL);
        1 (default) runs them one after the other.
    accuracy : AccuracyRule, optional
        The accuracy rule whose bounds the stationarity test of the analysis window uses
        (``settings.window_length`` > 0); default: the schema's.

    Returns
    -------
    SimulationResult
    """
    _validate_operating_point(drive_velocity, drive_speed, settings)
    compile_kernels_once()
    alpha, gamma, mu = _bit_rock_parameters(model, alpha, gamma, mu)
    if progress is None:
        progress = sys.stderr.isatty()
    started = wallclock.perf_counter()
    system = reduced_system(model, drive_velocity, drive_speed, settings)
    control = step_control(settings, accuracy)
    outputs = _integrate_batch(
        system, control, alpha, gamma, mu, model.basis.size, progress, threads
    )
    return assemble_result(
        model,
        settings,
        control,
        system,
        drive_velocity,
        drive_speed,
        (alpha, gamma, mu),
        outputs,
        started,
    )


class _ProgressBar:
    """A minimal terminal progress bar on stderr."""

    def __init__(self, total: int, width: int = 40):
        self.total, self.width = total, width
        self.started = wallclock.perf_counter()
        self.shown = -1

    def update(self, done: int):
        percent = int(100 * done / self.total) if self.total else 100
        if percent == self.shown:
            return
        self.shown = percent
        filled = self.width * done // self.total
        elapsed = wallclock.perf_counter() - self.started
        sys.stderr.write(
            f"\r[{'#' * filled}{'.' * (self.width - filled)}] {percent:3d}% {elapsed:6.1f} s"
        )
        sys.stderr.flush()

    def close(self):
        sys.stderr.write("\n")

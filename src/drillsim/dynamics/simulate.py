"""Run the nonlinear dynamics of a drillstring and collect its observables.

:func:`simulate` integrates one or several realisations of the bit-rock parameters at an
operating point (V0, Ω) over [0, t_f] and returns a :class:`SimulationResult` holding, per
realisation: the rate of penetration (eq. 23), the drilling efficiency (eqs. 12–14), the
maximum von Mises stress over x and t with where and when (eq. 24), an energy audit, the
status of the run, and decimated time series. :meth:`SimulationResult.to_dataset` turns it
into a CF-style xarray Dataset.
"""

from __future__ import annotations

import sys
import time as wallclock
from dataclasses import dataclass

import numpy as np

from drillsim.config import SimulationSettings
from drillsim.dynamics.integrator import integrate_realisation
from drillsim.dynamics.records import (
    INTEGRALS,
    REASONS,
    RUN,
    SERIES,
    STATION_SCALARS,
    STATION_SERIES,
)
from drillsim.dynamics.system import ReducedSystem, StepControl
from drillsim.fe.element import DOFS_PER_NODE, THETA_X, U, V, W
from drillsim.mechanics.contact import wall_constants
from drillsim.model.build import DrillstringModel
from drillsim.units import M_PER_H

STATUS_OK, STATUS_FAILED = 0, 1


@dataclass
class SimulationResult:
    """Observables of a batch of realisations at one operating point (SI units).

    Scalars have shape (B,), time series (B, n_times), station series
    (B, n_times, n_stations). The observables are taken over the analysis window
    [t_start, t_reached] (t_reached = t_final unless the run failed: a failed realisation
    keeps what it computed up to its failure, NaN only if it failed before t_start); the
    energy audit (work, dissipation, energy change, residual) over [0, t_reached].
    ``energy_residual`` is the energy the time integration removed (its numerical
    dissipation): work input − energy change − physical dissipation − bit work.
    """

    drive_velocity: float
    drive_speed: float
    alpha: np.ndarray
    gamma: np.ndarray
    mu: np.ndarray
    status: np.ndarray
    failure_reason: list
    t_reached: np.ndarray
    rop: np.ndarray
    efficiency: np.ndarray
    max_von_mises: np.ndarray
    max_von_mises_position: np.ndarray
    max_von_mises_time: np.ndarray
    mean_bit_velocity: np.ndarray
    off_rock_fraction: np.ndarray
    work_input: np.ndarray
    work_bit: np.ndarray
    energy_change: np.ndarray
    damping_dissipation: np.ndarray
    contact_dissipation: np.ndarray
    energy_residual: np.ndarray
    n_impacts: np.ndarray
    stick_slip_severity: np.ndarray
    stuck_fraction: np.ndarray
    lateral_velocity_rms: np.ndarray
    mechanical_specific_energy: np.ndarray
    max_contact_force: np.ndarray
    max_wall_force: np.ndarray
    max_line_load: np.ndarray
    mean_wall_force: np.ndarray
    contact_fraction: np.ndarray
    station_impacts: np.ndarray
    station_contact_fraction: np.ndarray
    station_max_contact_force: np.ndarray
    min_step: np.ndarray
    max_step: np.ndarray
    step_counts: dict
    gap: float
    times: np.ndarray
    series: dict
    station_positions: np.ndarray
    station_series: dict
    t_start: float
    t_final: float
    time_step: float
    n_steps: int
    n_iterations: int
    n_rejected: int
    wall_time: float

    @property
    def rop_m_per_h(self) -> np.ndarray:
        """Rate of penetration in m/h."""
        return self.rop / M_PER_H

    @property
    def relative_energy_residual(self) -> np.ndarray:
        """Energy audit residual over ∫P_in dt (dimensionless)."""
        return self.energy_residual / np.abs(self.work_input)

    def to_dataset(self, attrs: dict | None = None, realizations=None):
        """CF-style xarray Dataset (dims ``realization``, ``time``, ``station``).

        Parameters
        ----------
        attrs : dict, optional
            Extra global attributes (provenance: model version, config fingerprint).
        realizations : array_like of int, optional
            Realisation indices of the batch (default 0 … B−1).
        """
        from drillsim.io.files import simulation_dataset

        return simulation_dataset(self, attrs, realizations)


def reduced_system(
    model: DrillstringModel, drive_velocity: float, drive_speed: float, settings: SimulationSettings
) -> ReducedSystem:
    """The constants of the lifted reduced model at (V0, Ω), for the compiled integrator.

    Parameters
    ----------
    model : DrillstringModel
    drive_velocity, drive_speed : float
        V0 (m/s) and Ω (rad/s).
    settings : SimulationSettings
        For the stations.
    """
    fe, p = model.fe, model.parameters
    phi = np.ascontiguousarray(model.basis.vectors)
    n, m = phi.shape
    e_u, e_theta = fe.rigid_translation(), fe.rigid_spin()
    rigid_velocity = drive_velocity * e_u + drive_speed * e_theta
    m_e_u, m_e_theta = fe.mass @ e_u, fe.mass @ e_theta
    weights = np.full(fe.n_nodes, fe.element_length)
    weights[[0, -1]] *= 0.5
    # Φ as dense blocks over the DOFs each group of columns spans.
    nonzero_fields = [
        tuple(k for k in range(DOFS_PER_NODE) if np.any(phi[k::DOFS_PER_NODE, j] != 0.0))
        for j in range(m)
    ]
    # Columns whose fields overlap share a block over the union of their fields (the axial
    # and torsional modes join the static corrections on (u, θx)): the blocks' rows are
    # disjoint, so Φq writes each DOF once.
    groups = []
    for fields in map(set, nonzero_fields):
        overlapping = [g for g in groups if g & fields]
        groups = [g for g in groups if not g & fields] + [fields.union(*overlapping)]
    groups = [tuple(sorted(g)) for g in groups]
    group_of = [next(g for g in groups if set(f) <= set(g)) for f in nonzero_fields]
    rows, cols, data = [], [], []
    for signature in sorted(groups):
        columns = np.array([j for j in range(m) if group_of[j] == signature])
        dofs = np.sort(np.concatenate([np.arange(k, n, DOFS_PER_NODE) for k in signature]))
        rows.append(dofs)
        cols.append(columns)
        data.append(np.ascontiguousarray(phi[np.ix_(dofs, columns)].T).ravel())

    def pointer(parts):
        return np.concatenate([[0], np.cumsum([a.size for a in parts])]).astype(np.int64)  # noqa: E731

    field_basis = np.stack([phi[f::DOFS_PER_NODE] for f in (U, V, W, THETA_X)])
    field_cols = np.zeros((4, m), dtype=np.int64)
    field_ncols = np.zeros(4, dtype=np.int64)
    for k in range(4):
        nonzero = np.flatnonzero(np.any(field_basis[k] != 0.0, axis=0))
        field_cols[k, : nonzero.size] = nonzero
        field_ncols[k] = nonzero.size
    base0 = np.ascontiguousarray(model.initial_displacement, dtype=float)
    station_nodes = np.unique(
        np.rint(np.asarray(settings.stations) * p.n_elements).astype(np.int64)
    )
    state_scale = float(p.gap * np.sqrt(p.density * p.area * p.length))
    rigid_kinetic = 0.5 * float(rigid_velocity @ (fe.mass @ rigid_velocity))
    weight = float(p.density * p.area * p.gravity * p.length)
    lowest = float(np.min(model.basis.omega_squared))
    return ReducedSystem(
        rows=np.concatenate(rows).astype(np.int64),
        cols=np.concatenate(cols).astype(np.int64),
        data=np.concatenate(data),
        row_ptr=pointer(rows),
        col_ptr=pointer(cols),
        data_ptr=pointer(data),
        n_dofs=n,
        rows_cover_dofs=bool(np.concatenate(rows).size == n),
        omega_squared=np.ascontiguousarray(model.basis.omega_squared, dtype=float),
        damping=float(p.damping),
        stiffness_damping=float(p.damping_stiffness),
        modal_damping=np.ascontiguousarray(
            p.damping + p.damping_stiffness * model.basis.omega_squared, dtype=float
        ),
        base0=base0,
        rigid_velocity=rigid_velocity,
        rigid_load=phi.T @ (fe.mass @ rigid_velocity),
        lift_u=phi.T @ m_e_u,
        lift_theta=phi.T @ m_e_theta,
        mass_u=float(e_u @ m_e_u),
        mass_theta=float(e_theta @ m_e_theta),
        rigid_kinetic=rigid_kinetic,
        gravity_reduced=phi.T @ fe.gravity_load,
        gravity_base=float(fe.gravity_load @ base0),
        element_length=float(fe.element_length),
        section=fe.section.as_array(),
        wall=wall_constants(p),
        gravity_load=np.ascontiguousarray(fe.gravity_load, dtype=float),
        rho_j_nodal=fe.section.rho_j * weights,
        borehole_radius=float(p.borehole_radius),
        field_basis=np.ascontiguousarray(field_basis),
        field_cols=field_cols,
        field_ncols=field_ncols,
        stress_constants=np.array(
            [p.young_modulus, p.shear_modulus, p.inner_radius, p.outer_radius]
        ),
        station_nodes=station_nodes,
        state_scale=state_scale,
        # Datum-free: the drive's kinetic energy, a gap-sized drop of the weight and the
        # strain energy of a gap-sized deflection in the lowest vector of the basis.
        energy_scale=rigid_kinetic + weight * p.gap + 0.5 * lowest * state_scale**2,
        node_length=weights,
        stick_speed=float(settings.stick_threshold * drive_speed),
    )


def step_control(settings: SimulationSettings) -> StepControl:
    """The integrator's settings, with the output grid of ``output_stride`` × ``time_step``."""
    interval = settings.output_stride * settings.time_step
    n_out = int(np.floor(settings.t_final / interval + 1e-9)) + 1
    return StepControl(
        t_final=float(settings.t_final),
        output_interval=float(interval),
        n_out=n_out,
        adaptive=settings.step_control == "adaptive",
        time_step=float(settings.time_step),
        max_time_step=float(settings.max_time_step),
        min_time_step=float(settings.min_time_step),
        tolerance=float(settings.tolerance),
        step_tolerance=float(settings.step_tolerance),
        energy_tolerance=float(settings.energy_tolerance),
        max_iterations=int(settings.max_iterations),
        max_halvings=int(settings.max_halvings),
        newton=settings.iteration == "newton",
        tangent_refresh=int(settings.tangent_refresh),
        ramp_time=float(settings.drive_ramp_time),
        t_start=float(settings.t_start),
        recovered_stress=settings.stress_points == "recovered",
    )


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


def _failure_message(code: int, time: float, step: float) -> str:
    if code == 0:
        return ""
    return f"{REASONS[int(code)]} at t = {time:.6g} s (step {step:.3g} s)"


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

    Returns
    -------
    SimulationResult
    """
    _validate_operating_point(drive_velocity, drive_speed, settings)
    compile_kernels_once()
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
    if progress is None:
        progress = sys.stderr.isatty()
    started = wallclock.perf_counter()
    system = reduced_system(model, drive_velocity, drive_speed, settings)
    control = step_control(settings)
    n_batch, n_out, n_st = alpha.size, control.n_out, system.station_nodes.size
    series = np.full((n_batch, len(SERIES), n_out), np.nan)
    station_series = np.full((n_batch, len(STATION_SERIES), n_out, n_st), np.nan)
    station_scalars = np.zeros((n_batch, len(STATION_SCALARS), n_st))
    integrals = np.zeros((n_batch, len(INTEGRALS)))
    window = np.zeros((n_batch, len(INTEGRALS)))
    run = np.zeros((n_batch, len(RUN)))
    q0 = np.zeros(model.basis.size)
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

    # The kernel's flat outputs by name (their layouts are RUN, INTEGRALS, ... above).
    runs = {name: run[:, k] for k, name in enumerate(RUN)}
    total = {name: integrals[:, k] for k, name in enumerate(INTEGRALS)}
    observed = {name: window[:, k] for k, name in enumerate(INTEGRALS)}
    at_stations = {name: station_series[:, k] for k, name in enumerate(STATION_SERIES)}
    per_station = {name: station_scalars[:, k] for k, name in enumerate(STATION_SCALARS)}
    failed = runs["status"] != 0
    # A failed realisation keeps what it computed: its observables over
    # [t_start, t_reached] (NaN if it failed before t_start), its reason and time.
    duration = runs["t_reached"] - settings.t_start
    reached = duration > 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        per_time = lambda a: np.where(reached, a / np.where(reached, duration, 1.0), np.nan)  # noqa: E731
        efficiency = np.where(reached, observed["p_out"] / observed["p_in"], np.nan)
    in_window = lambda a: np.where(reached, a, np.nan)  # noqa: E731
    # Teale's mechanical specific energy: the energy delivered to the rock per volume of
    # rock removed, ∫P_out dt / (π R_bh² ∫u̇_bit⁺ dt).
    bit_area = np.pi * model.parameters.borehole_radius**2
    with np.errstate(invalid="ignore", divide="ignore"):
        mse = np.where(reached, observed["p_out"] / (bit_area * observed["rop"]), np.nan)
    energy_change = runs["last_energy"] - runs["first_energy"]
    residual = (
        total["p_in_full"] - energy_change - total["damping"] - total["contact"] - total["p_bit"]
    )
    fe = model.fe
    lateral_v = at_stations["lateral_v"]
    lateral_w = at_stations["lateral_w"]
    stations = {
        "lateral_displacement": np.hypot(lateral_v, lateral_w),
        "lateral_v": lateral_v,
        "lateral_w": lateral_w,
        "contact_force": at_stations["contact_force"],
    }
    reasons = [
        _failure_message(runs["failure"][b], runs["failure_time"][b], runs["failure_step"][b])
        for b in range(n_batch)
    ]
    step_counts = {
        name: runs[name].astype(np.int64)
        for name in (
            "n_steps",
            "n_iterations",
            "n_tangents",
            "n_factorisations",
            "n_restarts",
            "rejected_contact",
            "rejected_bit",
            "rejected_error",
            "rejected_iteration",
            "rejected_energy",
        )
    }
    station_values = lambda name: np.where(reached[:, None], per_station[name], np.nan)  # noqa: E731
    return SimulationResult(
        drive_velocity=float(drive_velocity),
        drive_speed=float(drive_speed),
        alpha=alpha,
        gamma=gamma,
        mu=mu,
        status=np.where(failed, STATUS_FAILED, STATUS_OK).astype(np.int8),
        failure_reason=reasons,
        t_reached=runs["t_reached"].copy(),
        rop=per_time(observed["rop"]),
        efficiency=efficiency,
        max_von_mises=in_window(runs["max_von_mises"]),
        max_von_mises_position=in_window(runs["max_von_mises_point"] * 0.5 * fe.element_length),
        max_von_mises_time=in_window(runs["max_von_mises_time"]),
        mean_bit_velocity=per_time(observed["bit_velocity"]),
        off_rock_fraction=per_time(observed["off_rock"]),
        work_input=total["p_in_full"].copy(),
        work_bit=total["p_bit"].copy(),
        energy_change=energy_change,
        damping_dissipation=total["damping"].copy(),
        contact_dissipation=total["contact"].copy(),
        energy_residual=residual,
        stick_slip_severity=in_window(
            (runs["max_bit_speed"] - runs["min_bit_speed"]) / (2.0 * drive_speed)
        ),
        stuck_fraction=per_time(observed["stuck"]),
        lateral_velocity_rms=np.sqrt(per_time(observed["lateral"])),
        mechanical_specific_energy=mse,
        n_impacts=in_window(runs["n_impacts"]),
        max_contact_force=in_window(runs["max_contact_force"]),
        max_wall_force=in_window(runs["max_wall_force"]),
        max_line_load=in_window(runs["max_line_load"]),
        mean_wall_force=per_time(observed["wall_force"]),
        contact_fraction=per_time(observed["contact_nodes"] / fe.n_nodes),
        station_impacts=station_values("impacts"),
        station_contact_fraction=station_values("contact_time")
        / np.where(reached, duration, np.nan)[:, None],
        station_max_contact_force=station_values("max_contact_force"),
        min_step=runs["min_step"].copy(),
        max_step=runs["max_step"].copy(),
        step_counts=step_counts,
        gap=float(model.parameters.gap),
        times=np.arange(n_out) * control.output_interval,
        series={name: series[:, k] for k, name in enumerate(SERIES)},
        station_positions=fe.x[system.station_nodes],
        station_series=stations,
        t_start=float(settings.t_start),
        t_final=float(settings.t_final),
        time_step=settings.time_step,
        n_steps=int(step_counts["n_steps"].sum()),
        n_iterations=int(step_counts["n_iterations"].sum()),
        n_rejected=int(sum(v.sum() for k, v in step_counts.items() if k.startswith("rejected"))),
        wall_time=wallclock.perf_counter() - started,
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

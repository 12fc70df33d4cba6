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

from .config import SimulationSettings
from .element import DOFS_PER_NODE, THETA_X, U, V, W
from .integrator import NewmarkSolver, StepRecord
from .model import DrillstringModel
from .observables import input_power, max_von_mises, output_power, positive_part

STATUS_OK, STATUS_FAILED = 0, 1


@dataclass
class SimulationResult:
    """Observables of a batch of realisations at one operating point (SI units).

    Scalars have shape (B,), time series (B, n_times), station series
    (B, n_times, n_stations).
    """

    drive_velocity: float
    drive_speed: float
    alpha: np.ndarray
    gamma: np.ndarray
    mu: np.ndarray
    status: np.ndarray
    failure_reason: list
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
    times: np.ndarray
    series: dict
    station_positions: np.ndarray
    station_series: dict
    t_final: float
    time_step: float
    n_steps: int
    n_iterations: int
    n_halvings: int
    wall_time: float

    @property
    def rop_m_per_h(self) -> np.ndarray:
        """Rate of penetration in m/h."""
        return self.rop * 3600.0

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
        from .io import simulation_dataset

        return simulation_dataset(self, attrs, realizations)


class _Accumulator:
    """Trapezoidal integrals over accepted sub-steps, and the running stress maximum."""

    def __init__(self, solver: NewmarkSolver, first: StepRecord, model: DrillstringModel):
        self.drive = (solver.rigid_velocity[U], solver.rigid_velocity[THETA_X])  # V0, Ω
        self.previous = first
        # Own copies: some rates are the record's arrays themselves.
        self.previous_rates = {k: np.array(v, dtype=float) for k, v in self._rates(first).items()}
        n_batch = first.bit_velocity.size
        self.integrals = {name: np.zeros_like(rate) for name, rate in self.previous_rates.items()}
        self.first_energy = self._energy(first)
        self.stress = np.zeros(n_batch)
        self.stress_node = np.zeros(n_batch)
        self.stress_time = np.zeros(n_batch)
        p = model.parameters
        self._stress_args = (model.fe.element_length, p.young_modulus, p.shear_modulus,
                             np.array([p.inner_radius, p.outer_radius]))
        self._element_stress = np.zeros(p.n_elements)
        self.update_stress(solver, solver.active)

    @staticmethod
    def _energy(r: StepRecord) -> np.ndarray:
        return r.kinetic_energy + r.strain_energy + r.gravity_energy + r.contact_energy

    def _rates(self, r: StepRecord) -> dict:
        """The integrands of the window integrals at one record."""
        v0, omega = self.drive
        return {
            "rop": positive_part(r.bit_velocity),
            "p_out": output_power(r.bit_velocity, r.bit_speed, r.bit_force, r.bit_torque),
            "p_in": input_power(v0, omega, r.drive_force, r.drive_torque),
            "p_in_full": v0 * r.drive_force + omega * r.drive_torque,
            "p_bit": -(r.bit_force * r.bit_velocity + r.bit_torque * r.bit_speed),
            "damping": r.damping_power,
            "contact": r.contact_dissipation,
            "bit_velocity": r.bit_velocity,
            "off_rock": (r.bit_velocity <= 0.0).astype(float),
        }

    def add(self, record: StepRecord, dt: float, rows: np.ndarray):
        """Integrate over a (sub-)step of ``rows``; the others keep their last record."""
        after = self._rates(record)
        for name, total in self.integrals.items():
            before = self.previous_rates[name]
            total[rows] += 0.5 * dt * (before[rows] + after[name][rows])
            before[rows] = after[name][rows]
        previous = self.previous
        for name in previous.__dataclass_fields__:
            getattr(previous, name)[rows] = getattr(record, name)[rows]

    def update_stress(self, solver: NewmarkSolver, rows: np.ndarray):
        q_total, _ = solver.total_state()
        for b in np.flatnonzero(rows):
            value, element = max_von_mises(q_total[b], *self._stress_args, self._element_stress)
            if value > self.stress[b]:
                self.stress[b] = value
                self.stress_node[b] = element
                self.stress_time[b] = solver.time[b]


def _validate_operating_point(drive_velocity, drive_speed, settings):
    for name, value in (("V0", drive_velocity), ("Omega", drive_speed),
                        ("t_final", settings.t_final)):
        if not np.isfinite(value):
            raise ValueError(f"{name}: must be a finite number, got {value}")
        if value <= 0:
            raise ValueError(f"{name}: must be > 0, got {value}")


def simulate(model: DrillstringModel, drive_velocity: float, drive_speed: float,
             settings: SimulationSettings, alpha=None, gamma=None, mu=None,
             progress: bool | None = None) -> SimulationResult:
    """Integrate the drillstring dynamics at (V0, Ω) for one or several realisations.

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
        Show a progress bar on stderr; default: when stderr is a terminal.

    Returns
    -------
    SimulationResult
    """
    _validate_operating_point(drive_velocity, drive_speed, settings)
    nominal = model.parameters.bit_rock
    alpha = np.atleast_1d(nominal.alpha if alpha is None else np.asarray(alpha, float))
    gamma = np.atleast_1d(nominal.gamma if gamma is None else np.asarray(gamma, float))
    mu = np.atleast_1d(nominal.mu if mu is None else np.asarray(mu, float))
    if not alpha.shape == gamma.shape == mu.shape:
        raise ValueError("alpha, gamma, mu: must have the same length")
    admissible = {"alpha": (alpha > 0.0, "> 0"), "gamma": (gamma >= 0.0, ">= 0"),
                  "mu": ((mu >= 0.0) & (mu <= 1.0), "in [0, 1]")}
    for name, values in (("alpha", alpha), ("gamma", gamma), ("mu", mu)):
        ok, bounds = admissible[name]
        bad = np.flatnonzero(~(np.isfinite(values) & ok))
        if bad.size:
            raise ValueError(f"{name}[{bad[0]}]: bit-rock parameter must be finite and {bounds}, "
                             f"got {values[bad[0]]}")
    if progress is None:
        progress = sys.stderr.isatty()
    started = wallclock.perf_counter()
    solver = NewmarkSolver.from_model(model, drive_velocity, drive_speed, alpha, gamma, mu,
                                      settings)
    n_steps = int(round(settings.t_final / settings.time_step))
    dt = settings.t_final / n_steps
    stride = settings.output_stride
    n_out = n_steps // stride + 1
    n_batch = alpha.size
    fe = model.fe
    station_nodes = np.unique(np.rint(np.asarray(settings.stations) * model.parameters.n_elements)
                              .astype(int))
    series_names = ("bit_velocity", "bit_speed", "bit_force", "bit_torque", "drive_force",
                    "drive_torque", "n_contacts")
    series = {name: np.full((n_batch, n_out), np.nan) for name in series_names}
    stations = {name: np.full((n_batch, n_out, station_nodes.size), np.nan)
                for name in ("lateral_displacement", "contact_force")}
    times = np.arange(n_out) * stride * dt

    def store(k: int, record: StepRecord):
        # A failed realisation's series stay NaN from its failure on, as when run alone.
        rows = solver.active
        for name in series_names:
            series[name][rows, k] = getattr(record, name)[rows]
        q_total, _ = solver.total_state()
        v = q_total[:, DOFS_PER_NODE * station_nodes + V]
        w = q_total[:, DOFS_PER_NODE * station_nodes + W]
        stations["lateral_displacement"][rows, k] = np.hypot(v, w)[rows]
        stations["contact_force"][rows, k] = solver._normal[:, station_nodes][rows]

    first = solver.record()
    # At t = 0 the evaluated force is that of the initial state.
    accumulator = _Accumulator(solver, first, model)
    store(0, first)

    def on_substep(s: NewmarkSolver, sub_dt: float, rows: np.ndarray):
        accumulator.add(s.record(), sub_dt, rows)
        accumulator.update_stress(s, rows)

    bar = _ProgressBar(n_steps) if progress else None
    for step in range(1, n_steps + 1):
        solver.advance(dt, on_substep)
        if step % stride == 0:
            store(step // stride, accumulator.previous)
        if bar is not None:
            bar.update(step)
        if not solver.active.any():
            break
    if bar is not None:
        bar.close()

    total = accumulator.integrals
    duration = settings.t_final
    energy_change = accumulator._energy(accumulator.previous) - accumulator.first_energy
    failed = ~solver.active
    nan_if_failed = lambda a: np.where(failed, np.nan, a)  # noqa: E731
    residual = total["p_in_full"] - energy_change - total["damping"] - total["contact"] - total["p_bit"]
    with np.errstate(invalid="ignore", divide="ignore"):
        efficiency = total["p_out"] / total["p_in"]
    return SimulationResult(
        drive_velocity=float(drive_velocity),
        drive_speed=float(drive_speed),
        alpha=alpha, gamma=gamma, mu=mu,
        status=np.where(failed, STATUS_FAILED, STATUS_OK).astype(np.int8),
        failure_reason=list(solver.failure),
        rop=nan_if_failed(total["rop"] / duration),
        efficiency=nan_if_failed(efficiency),
        max_von_mises=nan_if_failed(accumulator.stress),
        max_von_mises_position=nan_if_failed(fe.x[accumulator.stress_node.astype(int)]
                                             + 0.5 * fe.element_length),
        max_von_mises_time=nan_if_failed(accumulator.stress_time),
        mean_bit_velocity=nan_if_failed(total["bit_velocity"] / duration),
        off_rock_fraction=nan_if_failed(total["off_rock"] / duration),
        work_input=nan_if_failed(total["p_in_full"]),
        work_bit=nan_if_failed(total["p_bit"]),
        energy_change=nan_if_failed(energy_change),
        damping_dissipation=nan_if_failed(total["damping"]),
        contact_dissipation=nan_if_failed(total["contact"]),
        energy_residual=nan_if_failed(residual),
        times=times,
        series=series,
        station_positions=fe.x[station_nodes],
        station_series=stations,
        t_final=duration,
        time_step=dt,
        n_steps=n_steps,
        n_iterations=solver.total_iterations,
        n_halvings=solver.halvings,
        wall_time=wallclock.perf_counter() - started,
    )


class _ProgressBar:
    """A minimal terminal progress bar on stderr."""

    def __init__(self, total: int, width: int = 40):
        self.total, self.width = total, width
        self.started = wallclock.perf_counter()
        self.shown = -1

    def update(self, done: int):
        percent = int(100 * done / self.total)
        if percent == self.shown:
            return
        self.shown = percent
        filled = self.width * done // self.total
        elapsed = wallclock.perf_counter() - self.started
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {percent:3d}% "
                         f"{elapsed:6.1f} s")
        sys.stderr.flush()

    def close(self):
        sys.stderr.write("\n")

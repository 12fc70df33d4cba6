"""Newmark integration of the lifted reduced-order model with a fixed-point iteration.

The imposed drive motion is lifted (model.md §8)::

    Q(t) = Q0 + Q_rb(t) + Φ q(t),    Q_rb(t) = t (V0 e_u + Ω e_θ),

Q0 the initial (static) state, e_u and e_θ the unit rigid translation and spin (strain
free), Φ the M-orthonormal reduced basis. Projecting eq. 10 on Φ::

    q̈ + c q̇ + c Φᵀ[M] V_rb = Φᵀ F(Q, Q̇, Q̈),

with F the whole elastic, gravity, wall, bit-rock and gyroscopic force of
:func:`drillsim.forces.total_force`. Newmark's average acceleration rule (γ = ½, β = ¼)
makes q̇ₙ₊₁ and q̈ₙ₊₁ affine in qₙ₊₁, and the resulting nonlinear equations are solved by
the fixed-point iteration

    qₙ₊₁ ← qₙ₊₁ − S⁻¹ r(qₙ₊₁),    S = (4/Δt² + 2c/Δt) I + Λ + G,

where r is the reduced residual, Λ = ΦᵀKΦ and G a frozen approximation of the slopes of
the wall, friction and bit forces, rebuilt every ``tangent_refresh`` steps (G = 0, i.e.
``tangent_refresh: 0``, is the classical fixed-point iteration with the nonlinear forces
lagged). A step that does not converge within ``max_iterations`` is split in two halves,
up to ``max_halvings`` times; beyond that the realisation ends with a failure status.

Several realisations (different bit-rock parameters) are integrated together, which
shares the Python work of a step among them (1.5× cheaper per realisation in blocks of
16, BENCHMARKS.md). Every decision (convergence, halving, tangent rebuild) is taken per
realisation and every product is computed row by row, so realisation i gives the same
numbers, bit for bit, whatever batch it is in.

The drive force and torque are the generalised reactions conjugate to the lifted motion,
F_drive = e_uᵀ R and T_drive = e_θᵀ R, with R = [M]Q̈ + [C]Q̇ − F the residual of the full
equations; with this choice the reduced model's power balance is exact in continuous time
(V0 F_drive + Ω T_drive = d(energy)/dt + dissipation), and it tends to the residual at the
drive node as the basis grows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from .contact import wall_constants
from .element import DOFS_PER_NODE, THETA_X, U
from .forces import N_SCALARS, tangent_coefficients, total_force


@numba.njit(cache=True)
def _forces_batch(qp, qp_n, qdp_n, qddp_n, dt, base0, time, rigid_velocity, h, section, wall,
                  gravity_load, rho_j_nodal, alpha, gamma, mu, borehole_radius, active,
                  q_total, qd_total, qdd_total, force, node_normal, scalars):
    """Physical state from the reduced iterate and F for every active realisation.

    Realisation b is at time ``time[b]`` (the end of its step); rows not ``active`` are
    left untouched, so each row's result depends on that row's data only.
    """
    n_batch, n_dofs = qp.shape
    a1 = 2.0 / dt
    a2 = 4.0 / (dt * dt)
    a3 = 4.0 / dt
    for b in range(n_batch):
        if not active[b]:
            continue
        for k in range(n_dofs):
            dq = qp[b, k] - qp_n[b, k]
            q_total[b, k] = base0[k] + time[b] * rigid_velocity[k] + qp[b, k]
            qd_total[b, k] = rigid_velocity[k] + a1 * dq - qdp_n[b, k]
            qdd_total[b, k] = a2 * dq - a3 * qdp_n[b, k] - qddp_n[b, k]
        total_force(q_total[b], qd_total[b], qdd_total[b], h, section, wall, gravity_load,
                    rho_j_nodal, alpha[b], gamma[b], mu[b], borehole_radius, force[b],
                    node_normal[b], scalars[b])


class BlockBasis:
    """Φ stored as dense blocks over the fields each vector spans.

    Modes of the linear model are pure (one field group each, see
    :mod:`drillsim.reduction`), so Φ is block-sparse: an axial mode lives on the u DOFs, a
    bending mode on (v, θz) or (w, θy). Grouping the columns by the set of DOFs where they
    are nonzero cuts the cost of Φq and ΦᵀF about threefold; a vector that spans every
    field simply makes a dense block.
    """

    def __init__(self, basis: np.ndarray):
        n, m = basis.shape
        nonzero_fields = [tuple(k for k in range(DOFS_PER_NODE)
                                if np.any(basis[k::DOFS_PER_NODE, j] != 0.0)) for j in range(m)]
        rows, cols, blocks = [], [], []
        for signature in sorted(set(nonzero_fields)):
            columns = np.array([j for j in range(m) if nonzero_fields[j] == signature])
            dofs = np.sort(np.concatenate([np.arange(k, n, DOFS_PER_NODE) for k in signature]))
            rows.append(dofs)
            cols.append(columns)
            blocks.append(np.ascontiguousarray(basis[np.ix_(dofs, columns)]))
        self.rows = tuple(rows)
        self.cols = tuple(cols)
        self.blocks = tuple(blocks)
        self.n_dofs, self.size = n, m

    def expand(self, q: np.ndarray, out: np.ndarray) -> np.ndarray:
        """out = q Φᵀ for a batch q of shape (B, m); returns out, shape (B, n)."""
        out[:] = 0.0
        for rows, cols, block in zip(self.rows, self.cols, self.blocks):
            _expand_block(q, rows, cols, block, out)
        return out

    def project(self, force: np.ndarray) -> np.ndarray:
        """F Φ for a batch F of shape (B, n); returns shape (B, m)."""
        reduced = np.empty((force.shape[0], self.size))
        for rows, cols, block in zip(self.rows, self.cols, self.blocks):
            _project_block(force, rows, cols, block, reduced)
        return reduced


@numba.njit(cache=True)
def _expand_block(q, rows, cols, block, out):
    n_batch = q.shape[0]
    n_cols = cols.size
    gathered = np.empty(n_cols)
    for b in range(n_batch):
        for j in range(n_cols):
            gathered[j] = q[b, cols[j]]
        for i in range(rows.size):
            total = 0.0
            for j in range(n_cols):
                total += block[i, j] * gathered[j]
            out[b, rows[i]] += total


@numba.njit(cache=True)
def _project_block(force, rows, cols, block, reduced):
    n_batch = force.shape[0]
    acc = np.zeros((n_batch, cols.size))
    for i in range(rows.size):
        row = rows[i]
        for b in range(n_batch):
            f = force[b, row]
            for j in range(cols.size):
                acc[b, j] += block[i, j] * f
    for b in range(n_batch):
        for j in range(cols.size):
            reduced[b, cols[j]] = acc[b, j]


@dataclass
class StepRecord:
    """Quantities at the end of an accepted step, per realisation (arrays of shape (B,))."""

    time: np.ndarray
    bit_velocity: np.ndarray
    bit_speed: np.ndarray
    bit_force: np.ndarray
    bit_torque: np.ndarray
    drive_force: np.ndarray
    drive_torque: np.ndarray
    kinetic_energy: np.ndarray
    strain_energy: np.ndarray
    gravity_energy: np.ndarray
    contact_energy: np.ndarray
    damping_power: np.ndarray
    contact_dissipation: np.ndarray
    n_contacts: np.ndarray


@dataclass
class NewmarkSolver:
    """State and machinery of the batched reduced-model integration.

    Build it with :meth:`from_model`; advance with :meth:`advance`. Attributes ending in
    ``_phys`` are physical vectors Φ(·) of the reduced state, shape (B, n_dofs).
    """

    basis: np.ndarray            # Φ, (n, m)
    omega_squared: np.ndarray    # Λ diagonal, (m,)
    damping: float               # c, 1/s
    base0: np.ndarray            # Q0, (n,)
    rigid_velocity: np.ndarray   # V_rb, (n,)
    rigid_damping_load: np.ndarray  # c Φᵀ M V_rb, (m,)
    lift_u: np.ndarray           # Φᵀ M e_u, (m,)
    lift_theta: np.ndarray       # Φᵀ M e_θ, (m,)
    mass_u: float                # e_uᵀ M e_u, kg
    mass_theta: float            # e_θᵀ M e_θ, kg m²
    rigid_kinetic: float         # ½ V_rbᵀ M V_rb, J
    kernel_args: tuple           # (h, section, wall, gravity_load, rho_j_nodal)
    alpha: np.ndarray
    gamma: np.ndarray
    mu: np.ndarray
    borehole_radius: float
    tolerance: float
    max_iterations: int
    max_halvings: int
    tangent_refresh: int
    time: np.ndarray = None
    q: np.ndarray = None
    qd: np.ndarray = None
    qdd: np.ndarray = None
    q_phys: np.ndarray = None
    qd_phys: np.ndarray = None
    qdd_phys: np.ndarray = None
    active: np.ndarray = None
    failure: list = field(default_factory=list)
    steps_since_tangent: int = 0
    total_iterations: int = 0
    halvings: int = 0

    @classmethod
    def from_model(cls, model, drive_velocity, drive_speed, alpha, gamma, mu, settings):
        """Set up the lifted reduced system of ``model`` for a batch of bit-rock parameters.

        Parameters
        ----------
        model : DrillstringModel
        drive_velocity : float
            V0, m/s.
        drive_speed : float
            Ω, rad/s.
        alpha, gamma, mu : array_like, shape (B,)
            Bit-rock parameters α_BR (s/m), Γ_BR (N), μ_BR of each realisation.
        settings : SimulationSettings
        """
        fe, p = model.fe, model.parameters
        phi = np.ascontiguousarray(model.basis.vectors)
        e_u, e_theta = fe.rigid_translation(), fe.rigid_spin()
        rigid_velocity = drive_velocity * e_u + drive_speed * e_theta
        m_e_u, m_e_theta = fe.mass @ e_u, fe.mass @ e_theta
        weights = np.full(fe.n_nodes, fe.element_length)
        weights[[0, -1]] *= 0.5
        alpha, gamma, mu = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (alpha, gamma, mu))
        n_batch = alpha.size
        solver = cls(
            basis=phi,
            omega_squared=model.basis.omega_squared.copy(),
            damping=p.damping,
            base0=model.initial_displacement.copy(),
            rigid_velocity=rigid_velocity,
            rigid_damping_load=p.damping * (phi.T @ (fe.mass @ rigid_velocity)),
            lift_u=phi.T @ m_e_u,
            lift_theta=phi.T @ m_e_theta,
            mass_u=float(e_u @ m_e_u),
            mass_theta=float(e_theta @ m_e_theta),
            rigid_kinetic=0.5 * float(rigid_velocity @ (fe.mass @ rigid_velocity)),
            kernel_args=(fe.element_length, fe.section.as_array(), wall_constants(p),
                         fe.gravity_load, fe.section.rho_j * weights),
            alpha=alpha, gamma=gamma, mu=mu,
            borehole_radius=p.borehole_radius,
            tolerance=settings.tolerance,
            max_iterations=settings.max_iterations,
            max_halvings=settings.max_halvings,
            tangent_refresh=settings.tangent_refresh,
        )
        m, n = phi.shape[1], phi.shape[0]
        solver.q = np.zeros((n_batch, m))
        solver.qd = np.zeros((n_batch, m))
        solver.qdd = np.zeros((n_batch, m))
        solver.q_phys = np.zeros((n_batch, n))
        solver.qd_phys = np.zeros((n_batch, n))
        solver.qdd_phys = np.zeros((n_batch, n))
        solver.active = np.ones(n_batch, dtype=bool)
        solver.time = np.zeros(n_batch)
        solver.failure = [""] * n_batch
        solver._allocate()
        solver._initial_acceleration()
        return solver

    def set_reduced_state(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Start from reduced displacement q and velocity q̇ (shape (B, m) or (m,)) at t = 0.

        The accelerations are recomputed from the equations of motion.
        """
        self.q[:] = q
        self.qd[:] = qd
        self.block_basis.expand(self.q, self.q_phys)
        self.block_basis.expand(self.qd, self.qd_phys)
        self._initial_acceleration()

    # ------------------------------------------------------------------------------
    def _allocate(self):
        n_batch, n = self.q_phys.shape
        self._q_total = np.zeros((n_batch, n))
        self._qd_total = np.zeros((n_batch, n))
        self._qdd_total = np.zeros((n_batch, n))
        self._force = np.zeros((n_batch, n))
        self._normal = np.zeros((n_batch, n // DOFS_PER_NODE))
        self._scalars = np.zeros((n_batch, N_SCALARS))
        self._q_trial = np.zeros((n_batch, n))
        self._tangent = None
        self.block_basis = BlockBasis(self.basis)

    def _evaluate(self, time, dt, q_phys_trial, rows):
        """F at the trial state of ``rows``; returns the reduced force Φᵀ F, shape (B, m)."""
        _forces_batch(q_phys_trial, self.q_phys, self.qd_phys, self.qdd_phys, dt, self.base0,
                      time, self.rigid_velocity, *self.kernel_args, self.alpha, self.gamma,
                      self.mu, self.borehole_radius, rows, self._q_total,
                      self._qd_total, self._qdd_total, self._force, self._normal,
                      self._scalars)
        return self.block_basis.project(self._force)

    def _initial_acceleration(self):
        """q̈(0) from the equations of motion at t = 0 (a few passes for the gyroscopic term)."""
        for _ in range(3):
            base = self.base0
            self._q_total[:] = base + self.q_phys
            self._qd_total[:] = self.rigid_velocity + self.qd_phys
            self._qdd_total[:] = self.qdd_phys
            for b in range(self.q.shape[0]):
                total_force(self._q_total[b], self._qd_total[b], self._qdd_total[b],
                            *self.kernel_args, self.alpha[b], self.gamma[b], self.mu[b],
                            self.borehole_radius, self._force[b], self._normal[b],
                            self._scalars[b])
            self.qdd = (self.block_basis.project(self._force) - self.damping * self.qd
                        - self.rigid_damping_load)
            self.qdd_phys = self.block_basis.expand(self.qdd, np.empty_like(self.qdd_phys))

    def _build_tangent(self, rows=None):
        """Frozen slopes G of the wall, friction and bit forces in reduced coordinates.

        Rebuilt for ``rows`` (default: every active realisation) at their current state.
        """
        n_batch, m = self.q.shape
        n_nodes = self.q_phys.shape[1] // DOFS_PER_NODE
        if self._tangent is None:
            self._tangent = (np.zeros((n_batch, m, m)), np.zeros((n_batch, m, m)))
        stiff, damp = self._tangent
        rows = self.active if rows is None else rows
        arrays = [np.zeros(n_nodes) for _ in range(6)]
        phi = self.basis
        phi_u, phi_v, phi_w = phi[U::6], phi[1::6], phi[2::6]
        phi_t = phi[THETA_X::6]
        q_total, qd_total = self.total_state()
        _, _, wall, _, _ = self.kernel_args
        for b in np.flatnonzero(rows):
            stiff[b] = 0.0
            damp[b] = 0.0
            kn, cn, ca, ct, ny, nz = arrays
            bit_u, bit_t = tangent_coefficients(q_total[b], qd_total[b], wall, self.alpha[b],
                                                self.gamma[b], self.mu[b],
                                                self.borehole_radius, kn, cn, ca, ct, ny, nz)
            contact = np.flatnonzero(kn > 0)
            if contact.size:
                phi_n = ny[contact, None] * phi_v[contact] + nz[contact, None] * phi_w[contact]
                stiff[b] = phi_n.T @ (kn[contact, None] * phi_n)
                damp[b] = (phi_n.T @ (cn[contact, None] * phi_n)
                           + phi_u[contact].T @ (ca[contact, None] * phi_u[contact])
                           + phi_t[contact].T @ (ct[contact, None] * phi_t[contact]))
            damp[b] += bit_u * np.outer(phi_u[-1], phi_u[-1]) + bit_t * np.outer(phi_t[-1], phi_t[-1])
        self._factors = {}

    def _solver_for(self, dt):
        """S⁻¹ for the step dt: the inverse diagonal (m,) or dense inverses (B, m, m).

        S is small (m ≈ 50) and reused for ``tangent_refresh`` steps and several
        iterations each, so an explicit inverse is cheaper than LU solves.
        """
        diagonal = 4.0 / dt**2 + 2.0 * self.damping / dt + self.omega_squared
        if self._tangent is None:
            return 1.0 / diagonal
        if dt not in self._factors:
            stiff, damp = self._tangent
            self._factors[dt] = np.linalg.inv(np.diag(diagonal) + stiff + (2.0 / dt) * damp)
        return self._factors[dt]

    @staticmethod
    def _apply(inverse, residual):
        if inverse.ndim == 1:
            return residual * inverse
        return np.einsum("bij,bj->bi", inverse, residual)

    # ------------------------------------------------------------------------------
    def _try_step(self, dt, rows):
        """One Newmark step of size dt for ``rows``; returns (converged, iterations, state).

        A realisation stops iterating as soon as it has converged, so its result does not
        depend on the other realisations of the batch.
        """
        t_new = self.time + dt
        q_n, qd_n, qdd_n = self.q, self.qd, self.qdd
        q = q_n + dt * qd_n + 0.25 * dt * dt * qdd_n
        inverse = self._solver_for(dt)
        iterating = rows.copy()
        converged = np.zeros_like(rows)
        for iteration in range(1, self.max_iterations + 1):
            q_phys = self.block_basis.expand(q, self._q_trial)
            reduced_force = self._evaluate(t_new, dt, q_phys, iterating)
            qd = (2.0 / dt) * (q - q_n) - qd_n
            qdd = (4.0 / (dt * dt)) * (q - q_n) - (4.0 / dt) * qd_n - qdd_n
            residual = qdd + self.damping * qd + self.rigid_damping_load - reduced_force
            correction = self._apply(inverse, residual)
            correction[~iterating] = 0.0
            q = q - correction
            size = np.sqrt(np.einsum("ij,ij->i", correction, correction))
            scale = np.sqrt(np.einsum("ij,ij->i", q - q_n, q - q_n))
            done = iterating & ((size <= self.tolerance * scale) | (size < 1e-15))
            converged |= done
            iterating &= ~done
            if not iterating.any():
                break
        converged &= np.isfinite(q).all(axis=1)
        # The forces (and the recorded scalars) stay those of the last evaluation, within
        # the tolerance of the accepted iterate: a further evaluation would cost a third
        # of a step.
        qd = (2.0 / dt) * (q - q_n) - qd_n
        qdd = (4.0 / (dt * dt)) * (q - q_n) - (4.0 / dt) * qd_n - qdd_n
        return converged, iteration, (q, qd, qdd, self.block_basis.expand(q, np.empty_like(self.q_phys)))

    def _accept(self, dt, state, rows):
        q, qd, qdd, q_phys = state
        a1, a2, a3 = 2.0 / dt, 4.0 / (dt * dt), 4.0 / dt
        dq_phys = q_phys - self.q_phys
        qd_phys = a1 * dq_phys - self.qd_phys
        qdd_phys = a2 * dq_phys - a3 * self.qd_phys - self.qdd_phys
        for name, new in (("q", q), ("qd", qd), ("qdd", qdd), ("q_phys", q_phys),
                          ("qd_phys", qd_phys), ("qdd_phys", qdd_phys)):
            getattr(self, name)[rows] = new[rows]
        self.time[rows] += dt

    def advance(self, dt, on_substep, rows=None, depth=0):
        """Advance the active realisations by dt, halving where a step does not converge.

        Calls ``on_substep(self, dt, rows)`` after every accepted (sub-)step with the mask of
        the realisations it moved. Realisations that converge take the whole step; only
        the others are split in two halves, recursively up to ``max_halvings`` times, and
        still failing are deactivated with a reason. Every decision is per realisation,
        so realisation i gives the same numbers whatever batch it is in.
        """
        top = rows is None
        if top:
            rows = self.active.copy()
            if self.tangent_refresh and (self._tangent is None
                                         or self.steps_since_tangent >= self.tangent_refresh):
                self._build_tangent()
                self.steps_since_tangent = 0
        converged, iterations, state = self._try_step(dt, rows)
        self.total_iterations += iterations
        retry = rows & ~converged
        accepted = rows & converged
        if retry.any() and depth >= self.max_halvings:
            for b in np.flatnonzero(retry):
                self.failure[b] = (
                    "non-finite state" if not np.isfinite(state[0][b]).all() else
                    f"fixed-point iteration did not converge at t = {self.time[b] + dt:.6g} s "
                    f"with dt = {dt:.3g} s after {self.max_halvings} halvings")
                self.active[b] = False
            retry[:] = False
        self._accept(dt, state, accepted)
        if accepted.any():
            on_substep(self, dt, accepted)
        if retry.any():
            self.halvings += 1
            if self.tangent_refresh:
                self._build_tangent(retry)
            self.advance(0.5 * dt, on_substep, retry, depth + 1)
            self.advance(0.5 * dt, on_substep, retry & self.active, depth + 1)
        if top:
            self.steps_since_tangent += 1

    # ------------------------------------------------------------------------------
    def record(self) -> StepRecord:
        """Observables of the current (accepted) state."""
        scalars = self._scalars
        n_nodes = self.q_phys.shape[1] // DOFS_PER_NODE
        bit = DOFS_PER_NODE * (n_nodes - 1)
        qd_total = self.rigid_velocity + self.qd_phys
        # Drive reactions e_uᵀR, e_θᵀR: momentum rate + damping − applied generalised force.
        force_u = self._force[:, U::DOFS_PER_NODE].sum(axis=1)
        force_t = self._force[:, THETA_X::DOFS_PER_NODE].sum(axis=1)
        v0 = self.rigid_velocity[U]
        omega = self.rigid_velocity[THETA_X]
        c = self.damping
        # Row-wise products (einsum), so that each realisation's numbers do not depend on
        # the batch size through BLAS blocking.
        qd_u = np.einsum("ij,j->i", self.qd, self.lift_u)
        qd_t = np.einsum("ij,j->i", self.qd, self.lift_theta)
        drive_force = (np.einsum("ij,j->i", self.qdd, self.lift_u)
                       + c * (self.mass_u * v0 + qd_u) - force_u)
        drive_torque = (np.einsum("ij,j->i", self.qdd, self.lift_theta)
                        + c * (self.mass_theta * omega + qd_t) - force_t)
        # Q̇ᵀMQ̇ with Q̇ = V_rb + Φq̇ and ΦᵀMΦ = I.
        twice_kinetic = (2.0 * self.rigid_kinetic + 2.0 * (v0 * qd_u + omega * qd_t)
                         + np.einsum("ij,ij->i", self.qd, self.qd))
        # V_gravity = −F_gᵀQ; the rigid motion does no work against gravity (F_g is along
        # −z, V_rb along u and θx), so Q0 + Φq suffices.
        gravity_load = self.kernel_args[3]
        return StepRecord(
            time=self.time.copy(),
            bit_velocity=qd_total[:, bit].copy(),
            bit_speed=qd_total[:, bit + THETA_X].copy(),
            bit_force=scalars[:, 4].copy(),
            bit_torque=scalars[:, 5].copy(),
            drive_force=drive_force,
            drive_torque=drive_torque,
            kinetic_energy=0.5 * twice_kinetic + scalars[:, 6],
            strain_energy=scalars[:, 0].copy(),
            gravity_energy=-(self.base0 @ gravity_load
                             + np.einsum("ij,j->i", self.q_phys, gravity_load)),
            contact_energy=scalars[:, 1].copy(),
            damping_power=c * twice_kinetic,
            contact_dissipation=scalars[:, 2].copy(),
            n_contacts=scalars[:, 3].copy(),
        )

    def total_state(self):
        """Total Q and Q̇ of every realisation, shape (B, n_dofs)."""
        q_total = self.base0 + self.time[:, None] * self.rigid_velocity + self.q_phys
        return q_total, self.rigid_velocity + self.qd_phys

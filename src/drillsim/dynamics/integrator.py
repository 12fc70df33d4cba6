"""Compiled Newmark integration of the lifted reduced-order model, with step control.

The imposed drive motion is lifted (model.md §1)::

    Q(t) = Q0 + s(t) V_rb + Φ q(t),    V_rb = V0 e_u + Ω e_θ,

Q0 the initial shape (static or straight), e_u and e_θ the unit rigid translation and spin
(strain free), Φ the M-orthonormal reduced basis and s(t) the drive schedule: s = t for a
drive running from t = 0, or a cosine ramp of duration τ (ṡ rises from 0 to 1) for a
string started at rest. Projecting eq. 10 on Φ::

    q̈ + c q̇ + (c ṡ + s̈) Φᵀ[M]V_rb = Φᵀ F(Q, Q̇, Q̈),

F the elastic, gravity, wall, bit-rock and gyroscopic force of
:func:`drillsim.mechanics.forces.total_force`. Newmark's average acceleration rule (γ = ½, β = ¼)
makes q̇ₙ₊₁ and q̈ₙ₊₁ affine in qₙ₊₁; each step's nonlinear equations r(qₙ₊₁) = 0 are
solved by

- ``newton`` (default): qₙ₊₁ ← qₙ₊₁ − S⁻¹ r with S = (4/Δt² + 2c/Δt) I + Λ + G_K + (2/Δt) G_C,
  G the consistent tangent of the wall (normal stiffness and damping, the tangential
  stiffness of a pressed node, the coupling of friction to the normal force), the friction
  slopes and the bit-rock slopes, projected on Φ. G is rebuilt when the contact set or the
  bit's contact with the rock changes, every ``tangent_refresh`` steps, and within a step
  that converges slowly;
- ``fixed_point``: the paper's iteration, S = (4/Δt² + 2c/Δt) I + Λ (nonlinear forces
  lagged).

An iterate is accepted only when the correction is small against the step increment or
against the state scale, the state is finite, and the step does not create energy: the
energy balance of the step (ΔE − W_drive + D_damping + D_contact + W_bit) must stay below
``energy_tolerance`` times the energy that flowed in the step.

Step control (``step_control: adaptive``, the default): the local error of the
displacement, e = Δt²/12 ‖q̈ₙ₊₁ − q̈ₙ‖ (Zienkiewicz & Xie 1991, the β − 1/6 term of the
Newmark rule), is held below ``step_tolerance`` × the state scale gap·√(total mass); the
next step is Δt (0.9/ε)^(1/3) within [0.2, 2] × Δt and [min_time_step, max_time_step].
Steps end on the output grid, so the time series are states, not interpolations. A
rejected step is retried smaller; its reason (local error with a change of the contact set,
with a change of the bit's contact with the rock, other local error, iteration failure,
energy growth) is counted per run. ``step_control: fixed`` keeps Δt = ``time_step``,
halving a step that fails up to ``max_halvings`` times.

Each realisation is integrated alone by :func:`integrate_realisation` (compiled), so its
numbers do not depend on the batch it is in.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from drillsim.fe.element import DOFS_PER_NODE, THETA_X, U, V, W
from drillsim.mechanics.bitrock import bit_damping, xi
from drillsim.mechanics.contact import (
    normal_block,
    normal_force,
    normal_force_slopes,
    pressed,
    wall_friction_slopes,
)
from drillsim.mechanics.forces import (
    BIT_FORCE,
    BIT_TORQUE,
    CONTACT_DISSIPATION,
    CONTACT_ENERGY,
    GYRO_ENERGY,
    N_CONTACTS,
    N_SCALARS,
    STRAIN_ENERGY,
    total_force,
)
from drillsim.mechanics.observables import running_max_von_mises


class ReducedSystem(NamedTuple):
    """Constants of the lifted reduced model at one operating point (SI units).

    Φ is stored as dense blocks over the DOFs each group of columns spans (modes of the
    linear model are pure: an axial mode lives on u, a bending mode on (v, θz) or
    (w, θy)), concatenated in flat arrays: block k has rows ``rows[row_ptr[k]:row_ptr[k+1]]``,
    columns ``cols[col_ptr[k]:col_ptr[k+1]]`` and column-major data from ``data_ptr[k]``
    (OpenBLAS's dgemv is 1.2–3× faster on these tall blocks stored by columns, measured).
    """

    rows: np.ndarray  # int64, DOF indices of the blocks
    cols: np.ndarray  # int64, basis-vector indices of the blocks
    data: np.ndarray  # float64, block entries
    row_ptr: np.ndarray  # int64, (n_blocks + 1,)
    col_ptr: np.ndarray
    data_ptr: np.ndarray
    n_dofs: int
    rows_cover_dofs: bool  # the blocks' rows (disjoint) hold every DOF
    omega_squared: np.ndarray  # Λ diagonal, (m,), rad²/s²
    damping: float  # c, 1/s: the mass-proportional part, the only one a rigid motion sees
    stiffness_damping: float  # β, s: the stiffness-proportional part ([C] = c[M] + β[K])
    modal_damping: np.ndarray  # c + β ω², (m,), 1/s: ΦᵀCΦ (diagonal)
    base0: np.ndarray  # Q0, (n,)
    rigid_velocity: np.ndarray  # V_rb, (n,)
    rigid_load: np.ndarray  # Φᵀ M V_rb, (m,)
    lift_u: np.ndarray  # Φᵀ M e_u, (m,)
    lift_theta: np.ndarray  # Φᵀ M e_θ, (m,)
    mass_u: float  # e_uᵀ M e_u, kg
    mass_theta: float  # e_θᵀ M e_θ, kg m²
    rigid_kinetic: float  # ½ V_rbᵀ M V_rb, J
    gravity_reduced: np.ndarray  # Φᵀ F_g, (m,)
    gravity_base: float  # F_gᵀ Q0, J
    element_length: float  # h, m
    section: np.ndarray  # Section.as_array()
    wall: np.ndarray  # contact.wall_constants()
    gravity_load: np.ndarray  # F_g, (n,)
    rho_j_nodal: np.ndarray  # ρJ × nodal weight, (n_nodes,)
    borehole_radius: float  # R_bh, m
    field_basis: np.ndarray  # rows of Φ at u, v, w, θx of every node, (4, n_nodes, m)
    field_cols: np.ndarray  # int64 (4, m): columns where each of those fields is nonzero
    field_ncols: np.ndarray  # int64 (4,)
    stress_constants: np.ndarray  # (E, G, R_int, R_ext)
    station_nodes: np.ndarray  # int64
    state_scale: float  # gap √(ρ A L): reduced size of a gap-sized deflection
    energy_scale: float  # J: ½V_rbᵀMV_rb + ρAgL·gap + ½ω₁²(state_scale)², datum-free
    node_length: np.ndarray  # tributary length of each node (h, h/2 at the ends), m


class StepControl(NamedTuple):
    """Integration settings, from :class:`drillsim.config.SimulationSettings`."""

    t_final: float
    output_interval: float
    n_out: int
    adaptive: bool
    time_step: float
    max_time_step: float
    min_time_step: float
    tolerance: float
    step_tolerance: float
    energy_tolerance: float
    max_iterations: int
    max_halvings: int
    newton: bool
    tangent_refresh: int
    ramp_time: float
    t_start: float  # start of the analysis window, s
    recovered_stress: bool  # also the nodes (recovered strains) for the largest stress


# Time series rows (series[k, i_out]).
SERIES = (
    "bit_velocity",
    "bit_speed",
    "bit_force",
    "bit_torque",
    "drive_force",
    "drive_torque",
    "n_contacts",
    "step_size",
)
(
    S_BIT_VELOCITY,
    S_BIT_SPEED,
    S_BIT_FORCE,
    S_BIT_TORQUE,
    S_DRIVE_FORCE,
    S_DRIVE_TORQUE,
    S_N_CONTACTS,
    S_STEP_SIZE,
) = range(len(SERIES))
# Station series rows (station_series[k, i_out, station]).
STATION_SERIES = ("lateral_v", "lateral_w", "contact_force")
ST_V, ST_W, ST_FORCE = range(len(STATION_SERIES))
# Station scalars (station_scalars[k, station]).
STATION_SCALARS = ("impacts", "contact_time", "max_contact_force")
SS_IMPACTS, SS_CONTACT_TIME, SS_MAX_FORCE = range(len(STATION_SCALARS))
# Window integrals of the trapezoidal rule (integrals[k]).
INTEGRALS = (
    "rop",
    "p_out",
    "p_in",
    "p_in_full",
    "p_bit",
    "damping",
    "contact",
    "bit_velocity",
    "off_rock",
    "contact_nodes",
    "wall_force",
)
(
    I_ROP,
    I_P_OUT,
    I_P_IN,
    I_P_IN_FULL,
    I_P_BIT,
    I_DAMPING,
    I_CONTACT,
    I_BIT_VELOCITY,
    I_OFF_ROCK,
    I_CONTACT_NODES,
    I_WALL_FORCE,
) = range(len(INTEGRALS))
# Run scalars (run[k]).
RUN = (
    "status",
    "failure",
    "failure_time",
    "failure_step",
    "first_energy",
    "last_energy",
    "max_von_mises",
    "max_von_mises_point",
    "max_von_mises_time",
    "n_impacts",
    "max_contact_force",
    "n_steps",
    "n_iterations",
    "n_tangents",
    "rejected_contact",
    "rejected_bit",
    "rejected_error",
    "rejected_iteration",
    "rejected_energy",
    "min_step",
    "max_step",
    "t_reached",
    "n_factorisations",
    "n_restarts",
    "window_energy",
    "max_wall_force",
    "max_line_load",
)
(
    R_STATUS,
    R_FAILURE,
    R_FAILURE_TIME,
    R_FAILURE_STEP,
    R_FIRST_ENERGY,
    R_LAST_ENERGY,
    R_STRESS,
    R_STRESS_POINT,
    R_STRESS_TIME,
    R_IMPACTS,
    R_MAX_CONTACT_FORCE,
    R_STEPS,
    R_ITERATIONS,
    R_TANGENTS,
    R_REJ_CONTACT,
    R_REJ_BIT,
    R_REJ_ERROR,
    R_REJ_ITERATION,
    R_REJ_ENERGY,
    R_MIN_STEP,
    R_MAX_STEP,
    R_T_REACHED,
    R_FACTORISATIONS,
    R_RESTARTS,
    R_WINDOW_ENERGY,
    R_MAX_WALL_FORCE,
    R_MAX_LINE_LOAD,
) = range(len(RUN))

#: Failure codes (run[R_FAILURE]) and their messages.
FAILURES = {
    1: "the iteration did not converge",
    2: "the state became non-finite",
    3: "a step created energy",
    4: "the local error stayed above the tolerance",
}
FAIL_ITERATION, FAIL_NONFINITE, FAIL_ENERGY, FAIL_ERROR = 1, 2, 3, 4
#: Step outcomes inside the kernel.
_OK, _NOT_CONVERGED, _NONFINITE = 0, 1, 2


# ----------------------------------------------------------------------------------------
# Basis products.


@numba.njit(cache=True)
def _block(system, k):
    """Block k of Φ: its DOF rows, basis columns and dense entries (a column-major view,
    rows × cols)."""
    r0, r1 = system.row_ptr[k], system.row_ptr[k + 1]
    c0, c1 = system.col_ptr[k], system.col_ptr[k + 1]
    d0 = system.data_ptr[k]
    block = system.data[d0 : d0 + (r1 - r0) * (c1 - c0)].reshape((c1 - c0, r1 - r0)).T
    return system.rows[r0:r1], system.cols[c0:c1], block


@numba.njit(cache=True)
def expand(system, q, out):
    """out = Φ q (physical vector of a reduced one), shape (n_dofs,).

    One matrix-vector product (BLAS dgemv) per block of Φ; the blocks' rows are disjoint,
    so each entry is written once (DOFs in no block, if any, are zero).
    """
    if not system.rows_cover_dofs:
        out[:] = 0.0
    for k in range(system.row_ptr.size - 1):
        rows, cols, block = _block(system, k)
        gathered = np.empty(cols.size)
        for j in range(cols.size):
            gathered[j] = q[cols[j]]
        values = np.dot(block, gathered)
        for i in range(rows.size):
            out[rows[i]] = values[i]


@numba.njit(cache=True)
def project(system, force, out):
    """out = Φᵀ F (reduced vector of a physical one), shape (m,).

    One transposed matrix-vector product (BLAS dgemv) per block of Φ.
    """
    out[:] = 0.0
    for k in range(system.row_ptr.size - 1):
        rows, cols, block = _block(system, k)
        gathered = np.empty(rows.size)
        for i in range(rows.size):
            gathered[i] = force[rows[i]]
        values = np.dot(gathered, block)
        for j in range(cols.size):
            out[cols[j]] += values[j]


# ----------------------------------------------------------------------------------------
# Drive schedule s(t).


@numba.njit(cache=True)
def drive_schedule(t, ramp_time):
    """(s, ṡ, s̈) of the drive motion Q_rb = s(t) V_rb: s = t, or a cosine ramp of ṡ over τ."""
    if ramp_time <= 0.0 or t >= ramp_time:
        if ramp_time <= 0.0:
            return t, 1.0, 0.0
        return t - 0.5 * ramp_time, 1.0, 0.0
    a = np.pi / ramp_time
    return 0.5 * (t - np.sin(a * t) / a), 0.5 * (1.0 - np.cos(a * t)), 0.5 * a * np.sin(a * t)


# ----------------------------------------------------------------------------------------
# Tangent of the wall, friction and bit forces in reduced coordinates.


@numba.njit(cache=True)
def _add_weighted_gram(matrix, system, field_a, field_b, nodes, weights, count):
    """matrix += Σ_k w_k φ_a(n_k) φ_b(n_k)ᵀ over ``count`` nodes (one BLAS dgemm).

    φ_f(n) is the row of Φ at field f (0 u, 1 v, 2 w, 3 θx) of node n, restricted to the
    columns where that field is nonzero.
    """
    n_a, n_b = system.field_ncols[field_a], system.field_ncols[field_b]
    if count == 0 or n_a == 0 or n_b == 0:
        return
    cols_a, cols_b = system.field_cols[field_a], system.field_cols[field_b]
    fb = system.field_basis
    left = np.empty((n_a, count))
    right = np.empty((count, n_b))
    for k in range(count):
        node = nodes[k]
        w = weights[k]
        for i in range(n_a):
            left[i, k] = w * fb[field_a, node, cols_a[i]]
        for j in range(n_b):
            right[k, j] = fb[field_b, node, cols_b[j]]
    product = np.dot(left, right)
    for i in range(n_a):
        for j in range(n_b):
            matrix[cols_a[i], cols_b[j]] += product[i, j]


@numba.njit(cache=True)
def build_tangent(system, q, qd, alpha, gamma, mu, stiff, damp):
    """Reduced tangent G_K (stiffness) and G_C (damping) of −(wall + friction + bit forces).

    The wall terms are the slopes of the one wall law of :mod:`drillsim.mechanics.contact`
    (paper eqs. 2–4), with its convention at δ = 0 (a node on the closed pressed set gets
    the slopes of the pressed side): for a pressed node with unit normal n, the normal block
    ∂f/∂δ n nᵀ + f/r (I − n nᵀ) (:func:`~drillsim.mechanics.contact.normal_block`) on
    (v, w) and ∂f/∂δ̇ n nᵀ in damping (:func:`~drillsim.mechanics.contact.normal_force_slopes`);
    the friction slopes −∂F_a/∂u̇ and −∂T/∂θ̇x in damping and the dependence of the friction
    force and torque on f through the normal displacement and velocity
    (:func:`~drillsim.mechanics.contact.wall_friction_slopes`). The bit slopes −∂F_BR/∂u̇,
    −∂T_BR/∂ω (and −∂T_BR/∂u̇ through |F_BR|) go in damping. Left out: the geometric
    stiffness and the gyroscopic terms (small against Λ and 4/Δt²), and the turning of n in
    δ̇ = n · (v̇, ẇ), whose term c_FS δ³ (I − n nᵀ)(v̇, ẇ)/r vanishes for a radial velocity
    (tests/test_contact.py checks the rest against finite differences of the force).
    """
    gap, k1, k2, c_fs, mu_fs, r_bh, eps = (
        system.wall[0],
        system.wall[1],
        system.wall[2],
        system.wall[3],
        system.wall[4],
        system.wall[5],
        system.wall[6],
    )
    stiff[:, :] = 0.0
    damp[:, :] = 0.0
    n_nodes = q.size // DOFS_PER_NODE
    nodes = np.empty(n_nodes, dtype=np.int64)
    # Weights per contact node: 8 stiffness terms, 10 damping terms.
    ws = np.empty((8, n_nodes))
    wd = np.empty((10, n_nodes))
    count = 0
    for n in range(n_nodes):
        i = DOFS_PER_NODE * n
        v, w = q[i + V], q[i + W]
        r = np.sqrt(v * v + w * w)
        delta = r - gap
        if delta < 0.0 or r == 0.0:
            continue
        ny, nz = v / r, w / r
        rate = ny * qd[i + V] + nz * qd[i + W]
        if not pressed(delta, rate, k1, k2, c_fs):
            continue
        fn, _ = normal_force(delta, rate, k1, k2, c_fs)
        kn, cn = normal_force_slopes(delta, rate, k1, k2, c_fs)
        k_vv, k_ww, k_vw = normal_block(kn, fn, r, ny, nz)
        # Slopes of the friction force and torque (negated: the tangent is of −F).
        fa_f, ft_f, fa_u, ft_t = wall_friction_slopes(
            fn, qd[i + U], qd[i + THETA_X], mu_fs, r_bh, eps
        )
        fu, ft = -fa_f, -ft_f
        nodes[count] = n
        ws[0, count] = k_vv  # v v
        ws[1, count] = k_ww  # w w
        ws[2, count] = k_vw  # v w and w v
        ws[3, count] = fu * kn * ny  # u v
        ws[4, count] = fu * kn * nz  # u w
        ws[5, count] = ft * kn * ny  # θ v
        ws[6, count] = ft * kn * nz  # θ w
        wd[0, count] = cn * ny * ny
        wd[1, count] = cn * nz * nz
        wd[2, count] = cn * ny * nz
        wd[3, count] = -fa_u  # u u
        wd[4, count] = -ft_t  # θ θ
        wd[5, count] = fu * cn * ny
        wd[6, count] = fu * cn * nz
        wd[7, count] = ft * cn * ny
        wd[8, count] = ft * cn * nz
        count += 1
    _add_weighted_gram(stiff, system, 1, 1, nodes, ws[0], count)
    _add_weighted_gram(stiff, system, 2, 2, nodes, ws[1], count)
    _add_weighted_gram(stiff, system, 1, 2, nodes, ws[2], count)
    _add_weighted_gram(stiff, system, 2, 1, nodes, ws[2], count)
    _add_weighted_gram(stiff, system, 0, 1, nodes, ws[3], count)
    _add_weighted_gram(stiff, system, 0, 2, nodes, ws[4], count)
    _add_weighted_gram(stiff, system, 3, 1, nodes, ws[5], count)
    _add_weighted_gram(stiff, system, 3, 2, nodes, ws[6], count)
    _add_weighted_gram(damp, system, 1, 1, nodes, wd[0], count)
    _add_weighted_gram(damp, system, 2, 2, nodes, wd[1], count)
    _add_weighted_gram(damp, system, 1, 2, nodes, wd[2], count)
    _add_weighted_gram(damp, system, 2, 1, nodes, wd[2], count)
    _add_weighted_gram(damp, system, 0, 0, nodes, wd[3], count)
    _add_weighted_gram(damp, system, 3, 3, nodes, wd[4], count)
    _add_weighted_gram(damp, system, 0, 1, nodes, wd[5], count)
    _add_weighted_gram(damp, system, 0, 2, nodes, wd[6], count)
    _add_weighted_gram(damp, system, 3, 1, nodes, wd[7], count)
    _add_weighted_gram(damp, system, 3, 2, nodes, wd[8], count)
    bit = n_nodes - 1
    ub, wb = qd[DOFS_PER_NODE * bit + U], qd[DOFS_PER_NODE * bit + THETA_X]
    if ub > 0.0:
        slope_u, slope_w = bit_damping(ub, wb, alpha, gamma, mu, system.borehole_radius)
        nodes[0] = bit
        one = np.empty(1)
        one[0] = slope_u
        _add_weighted_gram(damp, system, 0, 0, nodes, one, 1)
        one[0] = slope_w
        _add_weighted_gram(damp, system, 3, 3, nodes, one, 1)
        # −∂T_BR/∂u̇ = μ R_bh ξ(ω) ∂|F_BR|/∂u̇.
        one[0] = mu * system.borehole_radius * xi(wb) * slope_u
        _add_weighted_gram(damp, system, 3, 0, nodes, one, 1)


@numba.njit(cache=True)
def _linear_diagonal(system, dt, i):
    """Entry i of the linear part of S: 4/Δt² + 2dᵢ/Δt + ω²ᵢ, dᵢ = c + βω²ᵢ."""
    return 4.0 / (dt * dt) + 2.0 * system.modal_damping[i] / dt + system.omega_squared[i]


@numba.njit(cache=True)
def _inverse_diagonal(system, dt, diagonal):
    """The inverse diagonal 1/(4/Δt² + 2c/Δt + ω²) of the fixed-point iteration matrix."""
    for i in range(system.omega_squared.size):
        diagonal[i] = 1.0 / _linear_diagonal(system, dt, i)


#: Step sizes whose S⁻¹ (for the current tangent) are kept.
N_CACHED = 4


@numba.njit(cache=True)
def _iteration_matrix(system, stiff, damp, dt, newton, inverse, diagonal):
    """(S⁻¹)ᵀ (Newton) or the inverse diagonal (fixed point) for the step dt.

    Stored transposed so that the correction S⁻¹r is a sum of columns, vectorised over
    the rows, each row's sum taken in the same order as a row-by-row dot product.
    """
    m = system.omega_squared.size
    _inverse_diagonal(system, dt, diagonal)
    if newton:
        s = stiff + (2.0 / dt) * damp
        for i in range(m):
            s[i, i] += _linear_diagonal(system, dt, i)
        inverse[:, :] = np.linalg.inv(s).T


# ----------------------------------------------------------------------------------------
# Force evaluation and records.


@numba.njit(cache=True)
def _physical_force(system, q_total, qd_total, qdd_total, alpha, gamma, mu, force, normal, scalars):
    """F(Q, Q̇, Q̈) of a physical state (paper eq. 10; :func:`total_force` with the model's
    constants), with the wall normals and the force's scalars."""
    total_force(
        q_total,
        qd_total,
        qdd_total,
        system.element_length,
        system.section,
        system.wall,
        system.gravity_load,
        system.rho_j_nodal,
        alpha,
        gamma,
        mu,
        system.borehole_radius,
        force,
        normal,
        scalars,
    )


@numba.njit(cache=True)
def _total_state(system, sched, qp, qdp, qddp, q_total, qd_total, qdd_total):
    """Q = Q0 + s V_rb + Φq, Q̇ = ṡ V_rb + Φq̇, Q̈ = s̈ V_rb + Φq̈ from the expanded state."""
    s, sd, sdd = sched
    for k in range(system.n_dofs):
        vr = system.rigid_velocity[k]
        q_total[k] = system.base0[k] + s * vr + qp[k]
        qd_total[k] = sd * vr + qdp[k]
        qdd_total[k] = sdd * vr + qddp[k]


@numba.njit(cache=True)
def _evaluate(
    system,
    q,
    q_n,
    qd_n,
    qdd_n,
    qp_n,
    qdp_n,
    qddp_n,
    dt,
    sched,
    alpha,
    gamma,
    mu,
    qp,
    q_total,
    qd_total,
    qdd_total,
    force,
    normal,
    scalars,
    reduced_force,
    predicted=False,
):
    """F at the Newmark state of the iterate q (end of the step) and its projection Φᵀ F.

    ``predicted``: q is the predictor qₙ + Δt q̇ₙ + ½Δt² q̈ₙ, whose image Φq is formed from
    the physical state of the step's start (Φqₙ + Δt Φq̇ₙ + ½Δt² Φq̈ₙ, three axpys) instead
    of a product with Φ (equal up to round-off).
    """
    s, sd, sdd = sched
    a1, a2, a3 = 2.0 / dt, 4.0 / (dt * dt), 4.0 / dt
    if predicted:
        half_dt2 = 0.5 * dt * dt
        for k in range(system.n_dofs):
            qp[k] = qp_n[k] + dt * qdp_n[k] + half_dt2 * qddp_n[k]
    else:
        expand(system, q, qp)
    for k in range(system.n_dofs):
        dq = qp[k] - qp_n[k]
        vr = system.rigid_velocity[k]
        q_total[k] = system.base0[k] + s * vr + qp[k]
        qd_total[k] = sd * vr + a1 * dq - qdp_n[k]
        qdd_total[k] = sdd * vr + a2 * dq - a3 * qdp_n[k] - qddp_n[k]
    _physical_force(system, q_total, qd_total, qdd_total, alpha, gamma, mu, force, normal, scalars)
    project(system, force, reduced_force)


@numba.njit(cache=True)
def _record(system, q, qd, qdd, sched, force, scalars, rec):
    """Rates and energies of a state: bit velocity and speed, F_BR, T_BR, drive force and
    torque, contacts, total energy, damping power, contact dissipation power, drive
    velocity and speed, kinetic energy (rec[0:13])."""
    s, sd, sdd = sched
    n_nodes = system.n_dofs // DOFS_PER_NODE
    force_u = 0.0
    force_t = 0.0
    for n in range(n_nodes):
        force_u += force[DOFS_PER_NODE * n + U]
        force_t += force[DOFS_PER_NODE * n + THETA_X]
    v0 = system.rigid_velocity[U]
    omega = system.rigid_velocity[THETA_X]
    c = system.damping
    qd_u = 0.0
    qd_t = 0.0
    qdd_u = 0.0
    qdd_t = 0.0
    qd_qd = 0.0
    qd_k_qd = 0.0
    gravity = system.gravity_base
    for j in range(q.size):
        qd_u += qd[j] * system.lift_u[j]
        qd_t += qd[j] * system.lift_theta[j]
        qdd_u += qdd[j] * system.lift_u[j]
        qdd_t += qdd[j] * system.lift_theta[j]
        qd_qd += qd[j] * qd[j]
        qd_k_qd += system.omega_squared[j] * qd[j] * qd[j]
        gravity += q[j] * system.gravity_reduced[j]
    # Drive reactions e_uᵀR, e_θᵀR (R = M Q̈ + C Q̇ − F), with Q̈_rb = s̈ V_rb.
    drive_force = qdd_u + sdd * system.mass_u * v0 + c * (sd * system.mass_u * v0 + qd_u) - force_u
    drive_torque = (
        qdd_t
        + sdd * system.mass_theta * omega
        + c * (sd * system.mass_theta * omega + qd_t)
        - force_t
    )
    twice_kinetic = (
        sd * sd * 2.0 * system.rigid_kinetic + 2.0 * sd * (v0 * qd_u + omega * qd_t) + qd_qd
    )
    bit = DOFS_PER_NODE * (n_nodes - 1)
    rec[0] = sd * v0 + _dot_row(system, qd, bit + U)  # bit velocity
    rec[1] = sd * omega + _dot_row(system, qd, bit + THETA_X)  # bit speed
    rec[2] = scalars[BIT_FORCE]
    rec[3] = scalars[BIT_TORQUE]
    rec[4] = drive_force
    rec[5] = drive_torque
    rec[6] = scalars[N_CONTACTS]
    # Energy: kinetic (+ gyroscopic), strain, gravity −F_gᵀQ, contact potential.
    rec[7] = (
        0.5 * twice_kinetic
        + scalars[GYRO_ENERGY]
        + scalars[STRAIN_ENERGY]
        - gravity
        + scalars[CONTACT_ENERGY]
    )
    rec[8] = c * twice_kinetic + system.stiffness_damping * qd_k_qd  # Q̇ᵀ[C]Q̇
    rec[9] = scalars[CONTACT_DISSIPATION]
    rec[10] = sd * v0
    rec[11] = sd * omega
    rec[12] = 0.5 * twice_kinetic + scalars[GYRO_ENERGY]


N_RECORD = 13


@numba.njit(cache=True)
def _dot_row(system, q, dof):
    """(Φ q)[dof] from the field rows of Φ (u or θx of a node)."""
    node = dof // DOFS_PER_NODE
    field = 0 if dof % DOFS_PER_NODE == U else 3
    total = 0.0
    for ia in range(system.field_ncols[field]):
        j = system.field_cols[field, ia]
        total += system.field_basis[field, node, j] * q[j]
    return total


@numba.njit(cache=True)
def _rates(rec, out):
    """Integrands of the window integrals (INTEGRALS order) from a record."""
    u_bit, w_bit, f_br, t_br, f_drive, t_drive = rec[0], rec[1], rec[2], rec[3], rec[4], rec[5]
    v_drive, w_drive = rec[10], rec[11]
    out[I_ROP] = max(u_bit, 0.0)
    out[I_P_OUT] = max(u_bit, 0.0) * max(-f_br, 0.0) + max(w_bit, 0.0) * max(-t_br, 0.0)
    out[I_P_IN] = max(v_drive, 0.0) * max(f_drive, 0.0) + max(w_drive, 0.0) * max(t_drive, 0.0)
    out[I_P_IN_FULL] = v_drive * f_drive + w_drive * t_drive
    out[I_P_BIT] = -(f_br * u_bit + t_br * w_bit)
    out[I_DAMPING] = rec[8]
    out[I_CONTACT] = rec[9]
    out[I_BIT_VELOCITY] = u_bit
    out[I_OFF_ROCK] = 1.0 if u_bit <= 0.0 else 0.0
    out[I_CONTACT_NODES] = rec[6]


@numba.njit(cache=True)
def _wall_load(system, normal):
    """Total wall normal force Σ|F_n| (N) and the largest line load |F_n|/ℓ_n (N/m) of a
    state: force measures that converge with the mesh, unlike a single node's force."""
    total = 0.0
    line = 0.0
    for nd in range(normal.size):
        f = -normal[nd]
        total += f
        line = max(line, f / system.node_length[nd])
    return total, line


# ----------------------------------------------------------------------------------------
# The integration of one realisation.


@numba.njit(cache=True)
def _on_ladder(dt, max_time_step):
    """The largest step max_time_step × 2^(−k/4) (k = 0, 1, …) not above dt.

    Adaptive steps take values on this ladder (ratio 1.19), so the iteration matrix is
    refactorised only when the step moves by a rung, not at every step.
    """
    if dt >= max_time_step:
        return max_time_step
    rung = np.ceil(-4.0 * np.log2(dt / max_time_step) - 1e-9)
    return max_time_step * 2.0 ** (-rung / 4.0)


@numba.njit(cache=True)
def consistent_acceleration(system, q, qd, t, alpha, gamma, mu, ramp_time, qdd):
    """q̈(t) of the state (q, q̇) from the equations of motion (three passes for the
    gyroscopic inertia): the initial acceleration, and the restart after a failed step."""
    n, m = system.n_dofs, q.size
    qp = np.zeros(n)
    qdp = np.zeros(n)
    qddp = np.zeros(n)
    q_total = np.empty(n)
    qd_total = np.empty(n)
    qdd_total = np.empty(n)
    force = np.empty(n)
    normal = np.empty(n // DOFS_PER_NODE)
    scalars = np.zeros(N_SCALARS)
    reduced = np.empty(m)
    s, sd, sdd = drive_schedule(t, ramp_time)
    expand(system, q, qp)
    expand(system, qd, qdp)
    qdd[:] = 0.0
    for _ in range(3):
        expand(system, qdd, qddp)
        _total_state(system, (s, sd, sdd), qp, qdp, qddp, q_total, qd_total, qdd_total)
        _physical_force(
            system, q_total, qd_total, qdd_total, alpha, gamma, mu, force, normal, scalars
        )
        project(system, force, reduced)
        for j in range(m):
            qdd[j] = (
                reduced[j]
                - system.modal_damping[j] * qd[j]
                - (system.damping * sd + sdd) * system.rigid_load[j]
            )


@numba.njit(cache=True, nogil=True)
def integrate_realisation(
    system,
    control,
    alpha,
    gamma,
    mu,
    q0,
    qd0,
    series,
    station_series,
    station_scalars,
    integrals,
    window,
    run,
):
    """Integrate one realisation over [0, t_f]; fill the output arrays in place.

    Parameters
    ----------
    system : ReducedSystem
    control : StepControl
    alpha, gamma, mu : float
        Bit-rock parameters α_BR (s/m), Γ_BR (N), μ_BR.
    q0, qd0 : ndarray, shape (m,)
        Initial reduced displacement and velocity.
    series : ndarray, shape (len(SERIES), n_out)
        Time series on the output grid (NaN where not reached).
    station_series : ndarray, shape (len(STATION_SERIES), n_out, n_stations)
    station_scalars : ndarray, shape (len(STATION_SCALARS), n_stations)
    integrals : ndarray, shape (len(INTEGRALS),)
        Trapezoidal integrals over [0, t_reached] (the energy audit).
    window : ndarray, shape (len(INTEGRALS),)
        The same over the analysis window [t_start, t_reached] (the observables).
    run : ndarray, shape (len(RUN),)
        Status, counters and extremes of the run; the extremes (stress, contact forces)
        and the impact counts are taken over the analysis window.
    """
    n, m = system.n_dofs, q0.size
    n_nodes = n // DOFS_PER_NODE
    n_st = system.station_nodes.size
    # State at the start of the step (reduced and physical).
    q_n = q0.copy()
    qd_n = qd0.copy()
    qdd_n = np.empty(m)
    consistent_acceleration(system, q_n, qd_n, 0.0, alpha, gamma, mu, control.ramp_time, qdd_n)
    qp_n = np.empty(n)
    qdp_n = np.empty(n)
    qddp_n = np.empty(n)
    expand(system, q_n, qp_n)
    expand(system, qd_n, qdp_n)
    expand(system, qdd_n, qddp_n)
    # Work arrays.
    q = np.empty(m)
    qd = np.empty(m)
    qdd = np.empty(m)
    correction = np.empty(m)
    residual = np.empty(m)
    reduced_force = np.empty(m)
    qp = np.empty(n)
    q_total = np.empty(n)
    qd_total = np.empty(n)
    qdd_total = np.empty(n)
    force = np.empty(n)
    force_n = np.empty(n)
    normal = np.zeros(n_nodes)
    normal_n = np.zeros(n_nodes)
    scalars = np.zeros(N_SCALARS)
    scalars_n = np.zeros(N_SCALARS)
    stiff = np.zeros((m, m))
    damp = np.zeros((m, m))
    diagonal = np.empty(m)
    # (S⁻¹)ᵀ of the current tangent for the last N_CACHED step sizes (the step moves between
    # a few rungs of the ladder and the output-grid landings between tangent rebuilds).
    cached_inverse = np.zeros((N_CACHED, m, m))
    cached_step = np.full(N_CACHED, -1.0)
    next_slot = 0
    slot = 0
    inverse = cached_inverse[0]
    rec_n = np.empty(N_RECORD)
    rec = np.empty(N_RECORD)
    rates_n = np.empty(len(INTEGRALS))
    rates = np.empty(len(INTEGRALS))
    contact_n = np.zeros(n_nodes, dtype=np.bool_)
    tangent_contact = np.zeros(n_nodes, dtype=np.bool_)
    # Initial record: the force of the initial state.
    sched = drive_schedule(0.0, control.ramp_time)
    _total_state(system, sched, qp_n, qdp_n, qddp_n, q_total, qd_total, qdd_total)
    _physical_force(
        system, q_total, qd_total, qdd_total, alpha, gamma, mu, force_n, normal_n, scalars_n
    )
    _record(system, q_n, qd_n, qdd_n, sched, force_n, scalars_n, rec_n)
    _rates(rec_n, rates_n)
    wall_total, line_load = _wall_load(system, normal_n)
    rates_n[I_WALL_FORCE] = wall_total
    integrals[:] = 0.0
    window[:] = 0.0
    run[:] = 0.0
    run[R_FIRST_ENERGY] = rec_n[7]
    run[R_MIN_STEP] = np.inf
    for nd in range(n_nodes):
        contact_n[nd] = normal_n[nd] < 0.0
    eps_time = 1e-12 * control.t_final
    if control.t_start <= eps_time:
        # The window starts at t = 0: the initial state is in it.
        run[R_WINDOW_ENERGY] = rec_n[7]
        stress, element = running_max_von_mises(
            q_total,
            system.element_length,
            system.stress_constants[0],
            system.stress_constants[1],
            system.stress_constants[2:4],
            0.0,
            system.section[6] != 0.0,
            control.recovered_stress,
        )
        run[R_STRESS] = max(stress, 0.0)
        run[R_STRESS_POINT] = max(element, 0)
        max_force = 0.0
        for nd in range(n_nodes):
            max_force = max(max_force, -normal_n[nd])
        run[R_MAX_CONTACT_FORCE] = max_force
        run[R_MAX_WALL_FORCE] = wall_total
        run[R_MAX_LINE_LOAD] = line_load
        for st in range(n_st):
            if contact_n[system.station_nodes[st]]:
                station_scalars[SS_MAX_FORCE, st] = -normal_n[system.station_nodes[st]]

    # Output 0.
    i_out = 0
    _store(system, series, station_series, 0, rec_n, normal_n, qp_n, np.nan)
    t = 0.0
    dt = control.time_step
    if control.adaptive:
        dt = min(dt, control.max_time_step)
    steps_since_tangent = control.tangent_refresh  # build at the first step
    tangent_ok = False
    matrix_dt = -1.0
    halvings = 0
    interval_min_dt = np.inf
    next_out_time = control.output_interval
    bit_on_n = rec_n[0] > 0.0
    tangent_bit = bit_on_n
    last_iterations = 0
    restarted = False
    while t < control.t_final - eps_time:
        # Land on the output grid (and, with fixed steps, on the grid of time_step).
        target = min(next_out_time, control.t_final)
        if t < control.t_start - eps_time:
            target = min(target, control.t_start)  # land on the window's start
        if not control.adaptive:
            grid = (np.floor(t / control.time_step + 1e-6) + 1.0) * control.time_step
            target = min(target, grid)
        step = min(dt, target - t)
        if target - t - step < 0.05 * step:
            step = target - t
        t_new = t + step
        sched = drive_schedule(t_new, control.ramp_time)
        # Iteration matrix: rebuild the tangent when the contact set or the bit's contact
        # with the rock changed, or periodically, or after a slow step.
        if control.newton:
            rebuild = (
                (not tangent_ok)
                or steps_since_tangent >= control.tangent_refresh
                or last_iterations > 4
                or bit_on_n != tangent_bit
            )
            if not rebuild:
                for nd in range(n_nodes):
                    if contact_n[nd] != tangent_contact[nd]:
                        rebuild = True
                        break
            if rebuild:
                sched_n = drive_schedule(t, control.ramp_time)
                for k in range(n):
                    vr = system.rigid_velocity[k]
                    q_total[k] = system.base0[k] + sched_n[0] * vr + qp_n[k]
                    qd_total[k] = sched_n[1] * vr + qdp_n[k]
                build_tangent(system, q_total, qd_total, alpha, gamma, mu, stiff, damp)
                tangent_contact[:] = contact_n
                tangent_bit = bit_on_n
                tangent_ok = True
                steps_since_tangent = 0
                matrix_dt = -1.0
                cached_step[:] = -1.0
                run[R_TANGENTS] += 1
        if step != matrix_dt:
            slot = -1
            for k in range(N_CACHED):
                if cached_step[k] == step:
                    slot = k
                    break
            if slot < 0:
                slot = next_slot
                next_slot = (next_slot + 1) % N_CACHED
                _iteration_matrix(
                    system, stiff, damp, step, control.newton, cached_inverse[slot], diagonal
                )
                cached_step[slot] = step
                run[R_FACTORISATIONS] += 1
            else:
                _inverse_diagonal(system, step, diagonal)
            inverse = cached_inverse[slot]
            matrix_dt = step
        # Newmark predictor (q̈ₙ₊₁ = q̈ₙ) and iteration.
        for j in range(m):
            q[j] = q_n[j] + step * qd_n[j] + 0.5 * step * step * qdd_n[j]
        outcome = _NOT_CONVERGED
        a1, a2, a3 = 2.0 / step, 4.0 / (step * step), 4.0 / step
        rigid_coefficient = system.damping * sched[1] + sched[2]
        previous_size = np.inf
        growth = 0
        iterations = 0
        rebuilt_inside = False
        for iteration in range(control.max_iterations):
            iterations += 1
            _evaluate(
                system,
                q,
                q_n,
                qd_n,
                qdd_n,
                qp_n,
                qdp_n,
                qddp_n,
                step,
                sched,
                alpha,
                gamma,
                mu,
                qp,
                q_total,
                qd_total,
                qdd_total,
                force,
                normal,
                scalars,
                reduced_force,
                iteration == 0,
            )
            for j in range(m):
                dq = q[j] - q_n[j]
                qd[j] = a1 * dq - qd_n[j]
                qdd[j] = a2 * dq - a3 * qd_n[j] - qdd_n[j]
                residual[j] = (
                    qdd[j]
                    + system.modal_damping[j] * qd[j]
                    + rigid_coefficient * system.rigid_load[j]
                    - reduced_force[j]
                )
            if control.newton:
                correction[:] = 0.0
                for j in range(m):  # column j of S⁻¹ times r_j
                    r_j = residual[j]
                    for i in range(m):
                        correction[i] += inverse[j, i] * r_j
            else:
                for i in range(m):
                    correction[i] = residual[i] * diagonal[i]
            increment = 0.0
            size = 0.0
            for j in range(m):
                q[j] -= correction[j]
                size += correction[j] * correction[j]
                increment += (q[j] - q_n[j]) ** 2
            size = np.sqrt(size)
            increment = np.sqrt(increment)
            if not np.isfinite(size):
                outcome = _NONFINITE
                break
            # Converged when the correction (or, for a contracting iteration, the error
            # left after it, ρ/(1 − ρ) × correction with ρ the observed contraction) is
            # below the tolerance times the step increment, or negligible against the
            # state scale.
            rate = size / previous_size if iteration > 0 else 1.0
            left = size if rate >= 0.5 else size * rate / (1.0 - rate)
            if left <= control.tolerance * increment or size <= 1e-12 * system.state_scale:
                outcome = _OK
                break
            # A correction that grows three times in a row: the iteration diverges.
            growth = growth + 1 if size > previous_size else 0
            previous_size = size
            if growth >= 3:
                break
            # Slow Newton: refresh the tangent at the iterate once within the step.
            if control.newton and iteration == 5 and not rebuilt_inside:
                build_tangent(system, q_total, qd_total, alpha, gamma, mu, stiff, damp)
                cached_step[:] = -1.0
                _iteration_matrix(system, stiff, damp, step, True, inverse, diagonal)
                cached_step[slot] = step
                run[R_FACTORISATIONS] += 1
                for nd in range(n_nodes):
                    tangent_contact[nd] = normal[nd] < 0.0
                tangent_bit = qd_total[n - DOFS_PER_NODE + U] > 0.0
                rebuilt_inside = True
                run[R_TANGENTS] += 1
        run[R_ITERATIONS] += iterations
        last_iterations = iterations
        for j in range(m):
            dq = q[j] - q_n[j]
            qd[j] = a1 * dq - qd_n[j]
            qdd[j] = a2 * dq - a3 * qd_n[j] - qdd_n[j]
        # Acceptance: energy of the step, then the local error.
        reject = 0  # 0 accept, 1 error, 2 iteration, 3 energy, 4 non-finite
        err = 0.0
        if outcome == _NONFINITE:
            reject = 4
        elif outcome == _NOT_CONVERGED:
            reject = 2
        else:
            for j in range(m):
                if not np.isfinite(q[j]):
                    reject = 4
            if reject == 0:
                _record(system, q, qd, qdd, sched, force, scalars, rec)
                _rates(rec, rates)
                wall_total, line_load = _wall_load(system, normal)
                rates[I_WALL_FORCE] = wall_total
                half = 0.5 * step
                work_in = half * (rates_n[I_P_IN_FULL] + rates[I_P_IN_FULL])
                dissipated = half * (
                    rates_n[I_DAMPING]
                    + rates[I_DAMPING]
                    + rates_n[I_CONTACT]
                    + rates[I_CONTACT]
                    + rates_n[I_P_BIT]
                    + rates[I_P_BIT]
                )
                change = rec[7] - rec_n[7]
                flow = (
                    abs(work_in)
                    + abs(half * (rates_n[I_DAMPING] + rates[I_DAMPING]))
                    + abs(half * (rates_n[I_CONTACT] + rates[I_CONTACT]))
                    + abs(half * (rates_n[I_P_BIT] + rates[I_P_BIT]))
                    + abs(change)
                    + abs(rec[12] - rec_n[12])
                )
                created = change - work_in + dissipated
                # The floor (round-off) is relative to the run's energy scale, not to the
                # energy itself, whose datum is arbitrary.
                if created > control.energy_tolerance * flow + 1e-9 * system.energy_scale:
                    reject = 3
                if reject == 0 and control.adaptive:
                    diff = 0.0
                    for j in range(m):
                        diff += (qdd[j] - qdd_n[j]) ** 2
                    err = (
                        step
                        * step
                        / 12.0
                        * np.sqrt(diff)
                        / (control.step_tolerance * system.state_scale)
                    )
                    if err > 1.0:
                        reject = 1
        if reject != 0:
            # Reasons: a change of the contact set or of the bit on the rock within the
            # step, or plain local error; iteration failure; energy growth.
            if reject == 1:
                changed = False
                for nd in range(n_nodes):
                    if (normal[nd] < 0.0) != contact_n[nd]:
                        changed = True
                        break
                if changed:
                    run[R_REJ_CONTACT] += 1
                elif (rec[0] > 0.0) != bit_on_n:
                    run[R_REJ_BIT] += 1
                else:
                    run[R_REJ_ERROR] += 1
            elif reject == 3:
                run[R_REJ_ENERGY] += 1
            else:
                run[R_REJ_ITERATION] += 1
            if reject != 1:
                tangent_ok = False  # the tangent may be what failed: rebuild it
            if reject == 3 and not restarted:
                # Restart from a consistent acceleration. The Newmark q̈ₙ of the last
                # accepted step satisfies the equations of motion at tₙ only to the
                # iteration tolerance times 4/Δt²; a retry at a much smaller step inherits
                # that residual as a power (q̇ᵀ δq̈) that does not shrink with Δt, and the
                # energy guard would reject every retry down to min_time_step.
                sched_n = drive_schedule(t, control.ramp_time)
                consistent_acceleration(
                    system, q_n, qd_n, t, alpha, gamma, mu, control.ramp_time, qdd_n
                )
                expand(system, qdd_n, qddp_n)
                _total_state(system, sched_n, qp_n, qdp_n, qddp_n, q_total, qd_total, qdd_total)
                _physical_force(
                    system, q_total, qd_total, qdd_total, alpha, gamma, mu, force, normal, scalars
                )
                _record(system, q_n, qd_n, qdd_n, sched_n, force, scalars, rec_n)
                _rates(rec_n, rates_n)
                rates_n[I_WALL_FORCE] = _wall_load(system, normal)[0]
                restarted = True
                run[R_RESTARTS] += 1
            if control.adaptive:
                factor = 0.25 if reject != 1 else max(0.1, 0.9 * err ** (-1.0 / 3.0))
                dt = _on_ladder(step * factor, control.max_time_step)
                if dt < control.min_time_step:
                    run[R_FAILURE] = (
                        FAIL_ERROR
                        if reject == 1
                        else FAIL_ENERGY
                        if reject == 3
                        else FAIL_NONFINITE
                        if reject == 4
                        else FAIL_ITERATION
                    )
                    break
            else:
                halvings += 1
                dt = 0.5 * step
                if halvings > control.max_halvings:
                    run[R_FAILURE] = (
                        FAIL_ENERGY
                        if reject == 3
                        else FAIL_NONFINITE
                        if reject == 4
                        else FAIL_ITERATION
                    )
                    break
            continue
        # Accept the step.
        restarted = False
        run[R_STEPS] += 1
        run[R_MIN_STEP] = min(run[R_MIN_STEP], step)
        run[R_MAX_STEP] = max(run[R_MAX_STEP], step)
        interval_min_dt = min(interval_min_dt, step)
        half = 0.5 * step
        for k in range(len(INTEGRALS)):
            integrals[k] += half * (rates_n[k] + rates[k])
        in_window = t >= control.t_start - eps_time
        if in_window:
            for k in range(len(INTEGRALS)):
                window[k] += half * (rates_n[k] + rates[k])
            _count_contacts(system, normal, contact_n, half, run, station_scalars)
            run[R_MAX_WALL_FORCE] = max(run[R_MAX_WALL_FORCE], wall_total)
            run[R_MAX_LINE_LOAD] = max(run[R_MAX_LINE_LOAD], line_load)
        for nd in range(n_nodes):
            contact_n[nd] = normal[nd] < 0.0
        # Shift the state: Φq of the accepted iterate and the Newmark rates in physical
        # coordinates (the evaluation above saw the iterate before its last correction).
        for j in range(m):
            q_n[j] = q[j]
            qd_n[j] = qd[j]
            qdd_n[j] = qdd[j]
        expand(system, q, qp)
        for k in range(n):
            dq = qp[k] - qp_n[k]
            qddp_n[k] = a2 * dq - a3 * qdp_n[k] - qddp_n[k]
            qdp_n[k] = a1 * dq - qdp_n[k]
            qp_n[k] = qp[k]
            q_total[k] = system.base0[k] + sched[0] * system.rigid_velocity[k] + qp[k]
        for k in range(N_RECORD):
            rec_n[k] = rec[k]
        for k in range(len(INTEGRALS)):
            rates_n[k] = rates[k]
        bit_on_n = rec[0] > 0.0
        t = t_new
        steps_since_tangent += 1
        if control.t_start > eps_time and abs(t - control.t_start) <= eps_time:
            t = control.t_start
            run[R_WINDOW_ENERGY] = rec_n[7]
        if t >= control.t_start - eps_time:
            stress, element = running_max_von_mises(
                q_total,
                system.element_length,
                system.stress_constants[0],
                system.stress_constants[1],
                system.stress_constants[2:4],
                run[R_STRESS],
                system.section[6] != 0.0,
                control.recovered_stress,
            )
            if stress > run[R_STRESS]:
                run[R_STRESS] = stress
                run[R_STRESS_POINT] = element
                run[R_STRESS_TIME] = t
        if abs(t - target) <= eps_time:
            t = target
            if abs(target - next_out_time) <= eps_time or target >= control.t_final:
                i_out += 1
                if i_out < control.n_out:
                    _store(system, series, station_series, i_out, rec, normal, qp, interval_min_dt)
                interval_min_dt = np.inf
                next_out_time = (i_out + 1) * control.output_interval
        # Next step size.
        if control.adaptive:
            # Δt_new = Δt (0.9/ε)^(1/3), at most twice the step proposed before (a step cut
            # short to land on the output grid does not shrink the next one) and at least
            # a fifth of the step taken; Δt (and its factorised iteration matrix) is kept
            # while the proposal is within [1, 1.25] × Δt.
            raw = 2.0 * dt if err <= 0.0 else step * 0.9 * err ** (-1.0 / 3.0)
            proposal = min(max(raw, 0.2 * step), 2.0 * dt)
            if dt <= proposal <= 1.25 * dt:
                proposal = dt
            dt = _on_ladder(
                min(max(proposal, control.min_time_step), control.max_time_step),
                control.max_time_step,
            )
        else:
            # Back to the fixed step once the fixed grid point is reached.
            if abs(t - target) <= eps_time:
                dt = control.time_step
                halvings = 0
            else:
                dt = step
    run[R_T_REACHED] = t
    run[R_LAST_ENERGY] = rec_n[7]
    if run[R_FAILURE] != 0.0:
        run[R_STATUS] = 1.0
        run[R_FAILURE_TIME] = t
        run[R_FAILURE_STEP] = dt
    return 0


@numba.njit(cache=True)
def _count_contacts(system, normal, contact_n, half, run, station_scalars):
    """Impact and station bookkeeping of an accepted step in the analysis window.

    A contact patch (run of adjacent nodes on the wall) that touches no node in contact
    before the step is a new impact; at each station, a new contact is an impact, the
    contact indicator is integrated (trapezoid over the step of length 2·half) and the
    largest normal force is kept. ``normal`` is the end of the step, ``contact_n`` its
    start.
    """
    n_nodes = normal.size
    impacts = 0
    nd = 0
    while nd < n_nodes:
        if normal[nd] < 0.0:
            start = nd
            while nd + 1 < n_nodes and normal[nd + 1] < 0.0:
                nd += 1
            stop = nd
            fresh = True
            for k in range(max(start - 1, 0), min(stop + 2, n_nodes)):
                if contact_n[k]:
                    fresh = False
                    break
            if fresh:
                impacts += 1
        nd += 1
    run[R_IMPACTS] += impacts
    for st in range(system.station_nodes.size):
        node = system.station_nodes[st]
        now = normal[node] < 0.0
        if now and not contact_n[node]:
            station_scalars[SS_IMPACTS, st] += 1
        if now or contact_n[node]:
            station_scalars[SS_CONTACT_TIME, st] += half * (
                (1.0 if now else 0.0) + (1.0 if contact_n[node] else 0.0)
            )
        station_scalars[SS_MAX_FORCE, st] = max(station_scalars[SS_MAX_FORCE, st], -normal[node])
    for nd in range(n_nodes):
        run[R_MAX_CONTACT_FORCE] = max(run[R_MAX_CONTACT_FORCE], -normal[nd])


@numba.njit(cache=True)
def _store(system, series, station_series, i_out, rec, normal, qp, dt_min):
    """Write the time series of output i_out from a record and the physical state."""
    series[S_BIT_VELOCITY, i_out] = rec[0]
    series[S_BIT_SPEED, i_out] = rec[1]
    series[S_BIT_FORCE, i_out] = rec[2]
    series[S_BIT_TORQUE, i_out] = rec[3]
    series[S_DRIVE_FORCE, i_out] = rec[4]
    series[S_DRIVE_TORQUE, i_out] = rec[5]
    series[S_N_CONTACTS, i_out] = rec[6]
    series[S_STEP_SIZE, i_out] = dt_min
    for st in range(system.station_nodes.size):
        i = DOFS_PER_NODE * system.station_nodes[st]
        station_series[ST_V, i_out, st] = system.base0[i + V] + qp[i + V]
        station_series[ST_W, i_out, st] = system.base0[i + W] + qp[i + W]
        station_series[ST_FORCE, i_out, st] = normal[system.station_nodes[st]]

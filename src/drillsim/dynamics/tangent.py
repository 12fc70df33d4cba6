"""The iteration matrix of a Newmark step: the tangent of the nonlinear forces in reduced
coordinates and its inverse.

Newton's matrix is S = (4/Δt² + 2d/Δt) I + Λ + G_K + (2/Δt) G_C, with d = c + βω² the
modal damping and G the consistent tangent of the wall (normal stiffness and damping, the
tangential stiffness of a pressed node, the coupling of friction to the normal force), the
friction slopes and the bit-rock slopes (:func:`build_tangent`); the paper's fixed point
keeps its linear diagonal only. The geometric stiffness and the gyroscopic terms are left
out of G (small against Λ and 4/Δt²).
"""

from __future__ import annotations

import numba
import numpy as np

from drillsim.fe.element import DOFS_PER_NODE, THETA_X, U, V, W
from drillsim.mechanics.bitrock import bit_damping, xi
from drillsim.mechanics.contact import (
    WALL_DAMPING,
    WALL_FRICTION,
    WALL_GAP,
    WALL_K1,
    WALL_K2,
    WALL_RADIUS,
    WALL_SIGN_VELOCITY,
    normal_block,
    normal_force,
    normal_force_slopes,
    pressed,
    wall_friction_slopes,
)


@numba.njit(cache=True)
def add_weighted_gram(matrix, system, field_a, field_b, nodes, weights, count):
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
    wall = system.wall
    gap, k1, k2, c_fs = wall[WALL_GAP], wall[WALL_K1], wall[WALL_K2], wall[WALL_DAMPING]
    mu_fs, r_bh, eps = wall[WALL_FRICTION], wall[WALL_RADIUS], wall[WALL_SIGN_VELOCITY]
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
    add_weighted_gram(stiff, system, 1, 1, nodes, ws[0], count)
    add_weighted_gram(stiff, system, 2, 2, nodes, ws[1], count)
    add_weighted_gram(stiff, system, 1, 2, nodes, ws[2], count)
    add_weighted_gram(stiff, system, 2, 1, nodes, ws[2], count)
    add_weighted_gram(stiff, system, 0, 1, nodes, ws[3], count)
    add_weighted_gram(stiff, system, 0, 2, nodes, ws[4], count)
    add_weighted_gram(stiff, system, 3, 1, nodes, ws[5], count)
    add_weighted_gram(stiff, system, 3, 2, nodes, ws[6], count)
    add_weighted_gram(damp, system, 1, 1, nodes, wd[0], count)
    add_weighted_gram(damp, system, 2, 2, nodes, wd[1], count)
    add_weighted_gram(damp, system, 1, 2, nodes, wd[2], count)
    add_weighted_gram(damp, system, 2, 1, nodes, wd[2], count)
    add_weighted_gram(damp, system, 0, 0, nodes, wd[3], count)
    add_weighted_gram(damp, system, 3, 3, nodes, wd[4], count)
    add_weighted_gram(damp, system, 0, 1, nodes, wd[5], count)
    add_weighted_gram(damp, system, 0, 2, nodes, wd[6], count)
    add_weighted_gram(damp, system, 3, 1, nodes, wd[7], count)
    add_weighted_gram(damp, system, 3, 2, nodes, wd[8], count)
    bit = n_nodes - 1
    ub, wb = qd[DOFS_PER_NODE * bit + U], qd[DOFS_PER_NODE * bit + THETA_X]
    if ub > 0.0:
        slope_u, slope_w = bit_damping(ub, wb, alpha, gamma, mu, system.borehole_radius)
        nodes[0] = bit
        one = np.empty(1)
        one[0] = slope_u
        add_weighted_gram(damp, system, 0, 0, nodes, one, 1)
        one[0] = slope_w
        add_weighted_gram(damp, system, 3, 3, nodes, one, 1)
        # −∂T_BR/∂u̇ = μ R_bh ξ(ω) ∂|F_BR|/∂u̇.
        one[0] = mu * system.borehole_radius * xi(wb) * slope_u
        add_weighted_gram(damp, system, 3, 0, nodes, one, 1)


@numba.njit(cache=True)
def linear_diagonal(system, dt, i):
    """Entry i of the linear part of S: 4/Δt² + 2dᵢ/Δt + ω²ᵢ, dᵢ = c + βω²ᵢ."""
    return 4.0 / (dt * dt) + 2.0 * system.modal_damping[i] / dt + system.omega_squared[i]


@numba.njit(cache=True)
def inverse_diagonal(system, dt, diagonal):
    """The inverse diagonal 1/(4/Δt² + 2c/Δt + ω²) of the fixed-point iteration matrix."""
    for i in range(system.omega_squared.size):
        diagonal[i] = 1.0 / linear_diagonal(system, dt, i)


#: Step sizes whose S⁻¹ (for the current tangent) are kept.
N_CACHED = 4


@numba.njit(cache=True)
def iteration_matrix(system, stiff, damp, dt, newton, inverse, diagonal):
    """(S⁻¹)ᵀ (Newton) or the inverse diagonal (fixed point) for the step dt.

    Stored transposed so that the correction S⁻¹r is a sum of columns, vectorised over
    the rows, each row's sum taken in the same order as a row-by-row dot product.
    """
    m = system.omega_squared.size
    inverse_diagonal(system, dt, diagonal)
    if newton:
        s = stiff + (2.0 / dt) * damp
        for i in range(m):
            s[i, i] += linear_diagonal(system, dt, i)
        inverse[:, :] = np.linalg.inv(s).T

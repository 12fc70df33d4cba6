"""Wall shock (Hunt–Crossley) and Coulomb friction between pipe and borehole.

Paper eqs. 2–4 and model.md §5. Contact is checked at every node. With the lateral
displacement (v, w) of a node, r = √(v² + w²) and the indentation δ = r − gap::

    F_n = −k1 δ − k2 δ³ − c_FS |δ|³ δ̇            (eq. 2, only while δ > 0)
    (F_y, F_z) = F_n (v, w) / r                   radial, pushing the pipe back
    F_a = −μ_FS |F_n| sgn(u̇)                      axial friction (eq. 3)
    T   = −μ_FS |F_n| R_bh sgn(θ̇x)                friction torque (eq. 4)

Signs are those that dissipate (the printed ones would drive the motion). Two choices of
ours, both documented in docs/model.md: F_n is clipped at zero (a separating pipe is not
pulled back by the damping term: no adhesion), and sgn is regularised as tanh(s/ε) with the
sliding speed s = u̇ for the axial force and s = R_bh θ̇x for the torque.
"""

from __future__ import annotations

import numba
import numpy as np

from drillsim.config import ModelParameters


def wall_constants(parameters: ModelParameters) -> np.ndarray:
    """Constants for :func:`wall_forces`: (gap, k1, k2, c_FS, μ_FS, R_bh, ε)."""
    w = parameters.wall
    return np.array(
        [
            parameters.gap,
            w.stiffness_linear,
            w.stiffness_cubic,
            w.damping,
            w.friction,
            parameters.borehole_radius,
            w.sign_velocity,
        ]
    )


@numba.njit(cache=True)
def wall_forces(q, qdot, constants, force, node_normal):
    """Add the wall shock and friction forces of every node to ``force``.

    Parameters
    ----------
    q, qdot : ndarray, shape (n_dofs,)
        Total displacements (m, rad) and velocities (m/s, rad/s).
    constants : ndarray
        From :func:`wall_constants`.
    force : ndarray, shape (n_dofs,)
        Accumulated in place (N, N m).
    node_normal : ndarray, shape (n_nodes,)
        Output: the normal force F_n of every node (N, ≤ 0; 0 off the wall).

    Returns
    -------
    potential : float
        Elastic contact energy Σ (k1 δ²/2 + k2 δ⁴/4), J.
    dissipation : float
        Power dissipated by the contact damping and friction, W (≥ 0).
    n_contacts : int
        Number of nodes touching the wall.
    """
    gap, k1, k2, c_fs, mu, r_bh, eps = (
        constants[0],
        constants[1],
        constants[2],
        constants[3],
        constants[4],
        constants[5],
        constants[6],
    )
    n_nodes = q.shape[0] // 6
    potential = 0.0
    dissipation = 0.0
    n_contacts = 0
    for n in range(n_nodes):
        i = 6 * n
        v = q[i + 1]
        w = q[i + 2]
        r = np.sqrt(v * v + w * w)
        delta = r - gap
        if delta <= 0.0:
            node_normal[n] = 0.0
            continue
        n_contacts += 1
        ny = v / r
        nz = w / r
        delta_rate = ny * qdot[i + 1] + nz * qdot[i + 2]
        elastic = -k1 * delta - k2 * delta**3
        fn = elastic - c_fs * delta**3 * delta_rate
        if fn > 0.0:
            fn = 0.0
        node_normal[n] = fn
        force[i + 1] += fn * ny
        force[i + 2] += fn * nz
        friction = mu * abs(fn)
        slide_u = np.tanh(qdot[i] / eps)
        slide_t = np.tanh(r_bh * qdot[i + 3] / eps)
        force[i] -= friction * slide_u
        force[i + 3] -= friction * r_bh * slide_t
        potential += 0.5 * k1 * delta * delta + 0.25 * k2 * delta**4
        dissipation += (elastic - fn) * delta_rate + friction * (
            slide_u * qdot[i] + r_bh * slide_t * qdot[i + 3]
        )
    return potential, dissipation, n_contacts


def wall_stiffness_blocks(v: np.ndarray, w: np.ndarray, parameters: ModelParameters):
    """Tangent stiffness of the elastic wall force, 2 × 2 per node in (v, w) (N/m).

    For a node pressed into the wall (δ ≥ 0), with n = (v, w)/r and f(δ) = k1 δ + k2 δ³,
    the tangent of −f(δ) n is  K = f'(δ) n nᵀ + f(δ)/r (I − n nᵀ). Nodes off the wall get
    zero blocks.

    Returns
    -------
    ndarray, shape (n_nodes, 2, 2)
    """
    k1, k2 = parameters.wall.stiffness_linear, parameters.wall.stiffness_cubic
    r = np.hypot(v, w)
    delta = r - parameters.gap
    active = delta >= 0.0
    safe_r = np.where(r > 0, r, 1.0)
    normal = np.stack([v / safe_r, w / safe_r], axis=-1)
    nn = normal[:, :, None] * normal[:, None, :]
    f = k1 * delta + k2 * delta**3
    df = k1 + 3.0 * k2 * delta**2
    blocks = df[:, None, None] * nn + (f / safe_r)[:, None, None] * (np.eye(2) - nn)
    blocks[~active] = 0.0
    return blocks

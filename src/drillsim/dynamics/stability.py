"""Linear stability of the torsional motion about steady drilling.

The mechanism, the fix and the runs:
docs/model.md#damping-and-the-torsional-modes.

While the bit drills at the drive's speeds (u̇_bit = V0, ω_bit = Ω), the bit torque of
eq. 6 acts on small torsional perturbations as a damper of coefficient

    d = −∂T_BR/∂ω = μ_BR |F_BR(V0)| R_bh ξ'(Ω)    (N m s/rad),

negative on the falling branch of ξ (Ω > 1.40 rad/s). Projected on the basis vectors that
carry twist, the linearised torsional equations are

    q̈ + (D + d φ_L φ_Lᵀ) q̇ + Λ q = 0,    D = diag(c + β ω²),

with φ_L the rows of Φ at θx of the bit. Every torsional mode of the fixed-free string
has φ_L² = 2/(ρJL), so under the paper's mass-proportional damping (β = 0) all of them
grow at the same rate −(c + d φ_L²)/2, whatever their frequency: the highest torsional
vector of any basis is as unstable as the first one, and the limit cycle depends on the
basis (issue 18). A stiffness-proportional part β ω² damps the higher ones.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg as la

from drillsim.fe.element import DOFS_PER_NODE, THETA_X
from drillsim.mechanics.bitrock import bit_damping
from drillsim.model.build import DrillstringModel


class TorsionalStability(NamedTuple):
    """Eigenvalues of the linearised torsional motion, one per oscillating pair.

    Attributes
    ----------
    frequency_hz : ndarray
        Damped natural frequencies, Hz, ascending.
    growth_rate : ndarray
        Real parts of the eigenvalues, 1/s (> 0: the perturbation grows).
    bit_damping : float
        d = −∂T_BR/∂ω at the operating point, N m s/rad (< 0 on the falling branch of ξ).
    """

    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    bit_damping: float


def torsional_stability(
    model: DrillstringModel,
    drive_velocity: float,
    drive_speed: float,
    alpha: float | None = None,
    gamma: float | None = None,
    mu: float | None = None,
) -> TorsionalStability:
    """Growth rates of the torsional vectors of the basis about steady drilling at (V0, Ω).

    Parameters
    ----------
    model : DrillstringModel
    drive_velocity, drive_speed : float
        V0 (m/s) and Ω (rad/s): the bit drills at these speeds.
    alpha, gamma, mu : float, optional
        Bit-rock parameters (s/m, N, 1); default the model's nominal ones.

    Returns
    -------
    TorsionalStability
    """
    p = model.parameters
    nominal = p.bit_rock
    alpha = nominal.alpha if alpha is None else alpha
    gamma = nominal.gamma if gamma is None else gamma
    mu = nominal.mu if mu is None else mu
    phi = model.basis.vectors
    twist = phi[THETA_X::DOFS_PER_NODE]
    columns = np.flatnonzero(np.any(twist != 0.0, axis=0))
    omega2 = model.basis.omega_squared[columns]
    bit_row = phi[DOFS_PER_NODE * (p.n_nodes - 1) + THETA_X, columns]
    _, slope = bit_damping(drive_velocity, drive_speed, alpha, gamma, mu, p.borehole_radius)
    damping = np.diag(p.damping + p.damping_stiffness * omega2) + slope * np.outer(bit_row, bit_row)
    n = columns.size
    companion = np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(omega2), -damping]])
    values = la.eigvals(companion)
    values = values[values.imag > 0.0]
    order = np.argsort(values.imag)
    values = values[order]
    return TorsionalStability(
        frequency_hz=values.imag / (2.0 * np.pi),
        growth_rate=values.real,
        bit_damping=float(slope),
    )

"""Bit-rock interaction at x = L (paper eqs. 5–6; its parameters: model.md §2).

Axial force on the bit, with u̇_bit the bit velocity (m/s)::

    F_BR = Γ_BR (exp(−α_BR u̇_bit) − 1)   if u̇_bit > 0       (eq. 5)
         = 0                              otherwise (the bit is off the rock)

Torque on the bit, with ω_bit = θ̇x(L, t) (rad/s)::

    T_BR = −μ_BR |F_BR| R_bh ξ(ω_bit)                           (eq. 6)

with the regularisation ξ(ω) = tanh(ω) + 2ω/(1 + ω²) of Khulief et al. (2007), the
reference the paper cites for eq. 6. ξ peaks near ω ≈ 1.40 rad/s and then decreases to 1,
a velocity-weakening law that drives stick-slip.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def xi(omega):
    """Regularisation function ξ(ω) = tanh ω + 2ω / (1 + ω²) (dimensionless, ω in rad/s)."""
    return np.tanh(omega) + 2.0 * omega / (1.0 + omega * omega)


@numba.njit(cache=True)
def xi_derivative(omega):
    """dξ/dω, s/rad."""
    t = np.tanh(omega)
    w2 = omega * omega
    return 1.0 - t * t + 2.0 * (1.0 - w2) / (1.0 + w2) ** 2


@numba.njit(cache=True)
def bit_force(bit_velocity, alpha, gamma):
    """Axial bit-rock force F_BR (N, ≤ 0), eq. 5.

    Parameters
    ----------
    bit_velocity : float
        u̇_bit, m/s.
    alpha : float
        α_BR, s/m.
    gamma : float
        Γ_BR, N.
    """
    if bit_velocity <= 0.0:
        return 0.0
    return gamma * (np.exp(-alpha * bit_velocity) - 1.0)


@numba.njit(cache=True)
def bit_torque(force, bit_speed, mu, borehole_radius):
    """Bit-rock torque T_BR (N m), eq. 6, from the axial force F_BR (N) and ω_bit (rad/s)."""
    return -mu * abs(force) * borehole_radius * xi(bit_speed)


@numba.njit(cache=True)
def bit_damping(bit_velocity, bit_speed, alpha, gamma, mu, borehole_radius):
    """Slopes −∂F_BR/∂u̇_bit (N s/m) and −∂T_BR/∂ω_bit (N m s/rad), for the iteration matrix."""
    if bit_velocity <= 0.0:
        return 0.0, 0.0
    decay = np.exp(-alpha * bit_velocity)
    force = gamma * (1.0 - decay)
    return gamma * alpha * decay, mu * force * borehole_radius * xi_derivative(bit_speed)

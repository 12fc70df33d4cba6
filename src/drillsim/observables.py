"""Observables of a run: von Mises stress, rate of penetration, drilling efficiency.

- Rate of penetration (paper eq. 23): rop = (1/(t_f − t_0)) ∫ u̇_bit⁺ dt.
- Efficiency (eqs. 12–14): E = ∫P_out dt / ∫P_in dt with
  P_out = u̇_bit⁺ (−F_BR)⁺ + ω_bit⁺ (−T_BR)⁺ and P_in = u̇(0)⁺ F_drive⁺ + θ̇x(0)⁺ T_drive⁺,
  where F_drive = −λ1 and T_drive = −λ4 are the force and torque the drive applies on the
  string (positive when pushing towards the bit and turning it forward).
- Von Mises stress (eq. 24, model.md §7): σ_VM = √(σ_xx² + 3(τ_xy² + τ_xz²)) with
  σ_xx = E ε_xx and τ = G γ from the strain set of model.md §3, maximised over the section
  (inner and outer radius; 8 angles plus the two where bending peaks) at every element.
"""

from __future__ import annotations

import numba
import numpy as np

N_ANGLES = 8


@numba.njit(cache=True)
def max_von_mises(q, h, young_modulus, shear_modulus, radii, element_stress):
    """Maximum von Mises stress over every element section (Pa).

    Parameters
    ----------
    q : ndarray, shape (n_dofs,)
        Total displacements Q (m, rad).
    h : float
        Element length, m.
    young_modulus, shear_modulus : float
        E and G, Pa.
    radii : ndarray
        Section radii where the stress is evaluated (R_int, R_ext), m.
    element_stress : ndarray, shape (n_elements,)
        Output: the section maximum of each element, Pa.

    Returns
    -------
    (float, int)
        The maximum over the mesh and the element where it occurs.
    """
    n_el = q.shape[0] // 6 - 1
    best = 0.0
    where = 0
    e2 = young_modulus * young_modulus
    g2 = 3.0 * shear_modulus * shear_modulus
    cosines = np.cos(2.0 * np.pi * np.arange(N_ANGLES) / N_ANGLES)
    sines = np.sin(2.0 * np.pi * np.arange(N_ANGLES) / N_ANGLES)
    for e in range(n_el):
        i = 6 * e
        j = i + 6
        du = (q[j] - q[i]) / h
        dv = (q[j + 1] - q[i + 1]) / h
        dw = (q[j + 2] - q[i + 2]) / h
        kappa = (q[j + 3] - q[i + 3]) / h
        dthy = (q[j + 4] - q[i + 4]) / h
        dthz = (q[j + 5] - q[i + 5]) / h
        gam_y = dv - 0.5 * (q[i + 5] + q[j + 5])
        gam_z = dw + 0.5 * (q[i + 4] + q[j + 4])
        stretch = du + 0.5 * (du * du + dv * dv + dw * dw)
        # Bending strain −y θz' + z θy' peaks along ±(−θz', θy'): evaluate there and at
        # N_ANGLES equally spaced points (the shear terms shift the maximum only slightly).
        bend = np.sqrt(dthy * dthy + dthz * dthz)
        if bend > 0.0:
            cos_peak, sin_peak = -dthz / bend, dthy / bend
        else:
            cos_peak, sin_peak = 1.0, 0.0
        section_max = 0.0
        for radius in radii:
            axial = stretch + 0.5 * radius * radius * kappa * kappa
            for k in range(N_ANGLES + 2):
                if k < N_ANGLES:
                    c, s = cosines[k], sines[k]
                elif k == N_ANGLES:
                    c, s = cos_peak, sin_peak
                else:
                    c, s = -cos_peak, -sin_peak
                y = radius * c
                z = radius * s
                strain = axial - y * dthz + z * dthy
                gxy = gam_y - z * kappa
                gxz = gam_z + y * kappa
                s2 = e2 * strain * strain + g2 * (gxy * gxy + gxz * gxz)
                if s2 > section_max:
                    section_max = s2
        section_max = np.sqrt(section_max)
        element_stress[e] = section_max
        if section_max > best:
            best = section_max
            where = e
    return best, where


def positive_part(x):
    """x⁺ = max(x, 0), elementwise."""
    return np.maximum(x, 0.0)


def output_power(bit_velocity, bit_speed, bit_force, bit_torque):
    """P_out = u̇_bit⁺ (−F_BR)⁺ + ω_bit⁺ (−T_BR)⁺, W (eq. 13)."""
    return (positive_part(bit_velocity) * positive_part(-bit_force)
            + positive_part(bit_speed) * positive_part(-bit_torque))


def input_power(drive_velocity, drive_speed, drive_force, drive_torque):
    """P_in = u̇(0)⁺ F_drive⁺ + θ̇x(0)⁺ T_drive⁺, W (eq. 14, F_drive = −λ1, T_drive = −λ4)."""
    return (positive_part(drive_velocity) * positive_part(drive_force)
            + positive_part(drive_speed) * positive_part(drive_torque))

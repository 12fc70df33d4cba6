"""Two-node, 12-DOF, three-dimensional Timoshenko beam element.

Nodal DOF order: (u, v, w, θx, θy, θz), the neutral-fibre displacements and the section
rotations (paper eq. 1). Interpolation is linear for every field; the transverse shear
terms are integrated with one Gauss point (reduced integration), which removes shear
locking (the element passes the thin-beam test, see ``tests/test_element.py``). With linear
interpolation the axial, torsional and bending strain measures are constant in an
element, so the one-point rule integrates the whole nonlinear strain energy exactly,
shear terms aside.

Strain measures (model.md §3, objective set)::

    a   = u' + (u'² + v'² + w'²) / 2            stretch of the neutral fibre
    κ   = θx'                                   twist rate
    γy  = v' − θz,   γz = w' + θy               transverse shear

Strain energy per unit length, integrated over the annular section::

    W = ½E [A a² + J a κ² + ¼ I_r4 κ⁴ + I (θy'² + θz'²)]
        + ½ κs G A (γy² + γz²) + ½ G J κ²

Its quadratic part gives the linear stiffness [K]; the remainder is the geometric
stiffness force of the paper's force operator F (eq. 10).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from drillsim.config import ModelParameters

DOFS_PER_NODE = 6
U, V, W, THETA_X, THETA_Y, THETA_Z = range(DOFS_PER_NODE)

#: Indices of the section constants packed for the kernels (:meth:`Section.as_array`):
#: EA, EI, GJ, κsGA, EJ, E I_r4, and the literal-strain flag (1.0: eq. 1 taken literally).
(
    SECTION_EA,
    SECTION_EI,
    SECTION_GJ,
    SECTION_KGA,
    SECTION_EJ,
    SECTION_E_IR4,
    SECTION_LITERAL,
) = range(7)
FIELD_NAMES = ("u", "v", "w", "theta_x", "theta_y", "theta_z")


@dataclass(frozen=True)
class Section:
    """Section and material constants of a uniform pipe (SI units).

    Attributes
    ----------
    rho_a : float
        ρA, mass per unit length, kg/m.
    rho_i : float
        ρI, transverse rotary inertia per length, kg m.
    rho_j : float
        ρJ, polar rotary inertia per length, kg m.
    ea, ei, gj, kga : float
        EA (N), EI (N m²), GJ (N m²), κs G A (N).
    ej, e_ir4 : float
        E J (N m²) and E I_r4 (N m⁴): the stretch–twist coupling constants.
    """

    rho_a: float
    rho_i: float
    rho_j: float
    ea: float
    ei: float
    gj: float
    kga: float
    ej: float
    e_ir4: float
    literal_shear: bool = False

    @classmethod
    def from_parameters(cls, p: ModelParameters) -> Section:
        e, g = p.young_modulus, p.shear_modulus
        return cls(
            rho_a=p.density * p.area,
            rho_i=p.density * p.second_moment,
            rho_j=p.density * p.polar_moment,
            ea=e * p.area,
            ei=e * p.second_moment,
            gj=g * p.polar_moment,
            kga=p.shear_factor * g * p.area,
            ej=e * p.polar_moment,
            e_ir4=e * p.sixth_moment,
            literal_shear=p.strain_measure == "literal",
        )

    def as_array(self) -> np.ndarray:
        """Constants packed for the compiled kernels: (EA, EI, GJ, κsGA, EJ, E I_r4, literal).

        The last entry is 1.0 for the literal shear strains of eq. 1 (see
        :func:`element_strains`), 0.0 for the objective set.
        """
        return np.array(
            [
                self.ea,
                self.ei,
                self.gj,
                self.kga,
                self.ej,
                self.e_ir4,
                1.0 if self.literal_shear else 0.0,
            ]
        )


def _pair(value: float) -> np.ndarray:
    return value * np.array([[1.0, -1.0], [-1.0, 1.0]])


def element_stiffness(section: Section, h: float) -> np.ndarray:
    """Linear stiffness matrix of one element, 12 × 12 (N/m, N, N m / rad).

    Parameters
    ----------
    section : Section
        Section constants.
    h : float
        Element length, m.
    """
    k = np.zeros((12, 12))
    a, b = np.arange(6), np.arange(6, 12)
    for field_index, rigidity in (
        (U, section.ea),
        (THETA_X, section.gj),
        (THETA_Y, section.ei),
        (THETA_Z, section.ei),
    ):
        idx = [a[field_index], b[field_index]]
        k[np.ix_(idx, idx)] += _pair(rigidity / h)
    # Shear at the element midpoint (one-point rule):
    #   γy = (v2 − v1)/h − (θz1 + θz2)/2,   γz = (w2 − w1)/h + (θy1 + θy2)/2.
    gamma_y = np.zeros(12)
    gamma_y[[a[V], b[V]]] = [-1.0 / h, 1.0 / h]
    gamma_y[[a[THETA_Z], b[THETA_Z]]] = -0.5
    gamma_z = np.zeros(12)
    gamma_z[[a[W], b[W]]] = [-1.0 / h, 1.0 / h]
    gamma_z[[a[THETA_Y], b[THETA_Y]]] = 0.5
    k += section.kga * h * (np.outer(gamma_y, gamma_y) + np.outer(gamma_z, gamma_z))
    return k


def element_mass(section: Section, h: float) -> np.ndarray:
    """Consistent mass matrix of one element, 12 × 12 (kg, kg m²).

    Translations carry ρA, the twist ρJ and the transverse rotations ρI (rotary
    inertia of the Timoshenko beam), each with the linear-interpolation mass h/6 [2 1; 1 2].
    """
    m = np.zeros((12, 12))
    consistent = (h / 6.0) * np.array([[2.0, 1.0], [1.0, 2.0]])
    inertia = (
        section.rho_a,
        section.rho_a,
        section.rho_a,
        section.rho_j,
        section.rho_i,
        section.rho_i,
    )
    for field_index, value in enumerate(inertia):
        idx = [field_index, 6 + field_index]
        m[np.ix_(idx, idx)] += value * consistent
    return m


@numba.njit(cache=True)
def element_strains(q, e, h, literal=False):
    """Strain measures of element ``e`` (constant in the element; shear at the midpoint).

    With ``literal`` False (the objective set of model.md §3) γy = v' − θz and
    γz = w' + θy. With ``literal`` True, eq. 1 taken literally (the Green–Lagrange shear
    strains of its kinematics, θy and θz fixed-frame angles, small): with c, s the cosine
    and sine of θx at the midpoint, γy = v' c + w' s − θz and γz = −v' s + w' c + θy, so
    spinning a bent pipe changes its shear strain (model.md §3).

    Returns
    -------
    tuple of float
        u', v', w', κ = θx', θy', θz', γy, γz, and the stretch
        a = u' + (u'² + v'² + w'²)/2 (dimensionless, 1/m for the rotation gradients).
    """
    i = 6 * e
    j = i + 6
    du = (q[j + U] - q[i + U]) / h
    dv = (q[j + V] - q[i + V]) / h
    dw = (q[j + W] - q[i + W]) / h
    kappa = (q[j + THETA_X] - q[i + THETA_X]) / h
    dthy = (q[j + THETA_Y] - q[i + THETA_Y]) / h
    dthz = (q[j + THETA_Z] - q[i + THETA_Z]) / h
    if literal:
        spin = 0.5 * (q[i + THETA_X] + q[j + THETA_X])
        c, s = np.cos(spin), np.sin(spin)
        gam_y = dv * c + dw * s - 0.5 * (q[i + THETA_Z] + q[j + THETA_Z])
        gam_z = -dv * s + dw * c + 0.5 * (q[i + THETA_Y] + q[j + THETA_Y])
    else:
        gam_y = dv - 0.5 * (q[i + THETA_Z] + q[j + THETA_Z])
        gam_z = dw + 0.5 * (q[i + THETA_Y] + q[j + THETA_Y])
    stretch = du + 0.5 * (du * du + dv * dv + dw * dw)
    return du, dv, dw, kappa, dthy, dthz, gam_y, gam_z, stretch


@numba.njit(cache=True)
def internal_force(q, h, constants, force):
    """Elastic internal force f_int(Q) = ∂U/∂Q of the whole mesh, and the strain energy U.

    Parameters
    ----------
    q : ndarray, shape (n_dofs,)
        Total generalised displacements Q (m, rad).
    h : float
        Element length, m.
    constants : ndarray, shape (6,)
        (EA, EI, GJ, κsGA, EJ, E I_r4) from :meth:`Section.as_array`.
    force : ndarray, shape (n_dofs,)
        Output, overwritten with f_int (N, N m).

    Returns
    -------
    float
        Strain energy U, J.
    """
    ea, ei, gj, kga, ej, e_ir4 = (
        constants[SECTION_EA],
        constants[SECTION_EI],
        constants[SECTION_GJ],
        constants[SECTION_KGA],
        constants[SECTION_EJ],
        constants[SECTION_E_IR4],
    )
    literal = constants.size > SECTION_LITERAL and constants[SECTION_LITERAL] != 0.0
    n_el = q.shape[0] // 6 - 1
    force[:] = 0.0
    energy = 0.0
    for e in range(n_el):
        i = 6 * e
        j = i + 6
        du, dv, dw, kappa, dthy, dthz, gam_y, gam_z, stretch = element_strains(q, e, h, literal)
        axial = ea * stretch + 0.5 * ej * kappa * kappa  # ∂W/∂a
        torque = ej * stretch * kappa + 0.5 * e_ir4 * kappa**3 + gj * kappa  # ∂W/∂κ
        shear_y = kga * gam_y
        shear_z = kga * gam_z
        fu = axial * (1.0 + du)
        if literal:
            # γ depends on θx at the midpoint: ∂γy/∂θx = γz − θy, ∂γz/∂θx = −(γy + θz).
            spin = 0.5 * (q[i + THETA_X] + q[j + THETA_X])
            c, s = np.cos(spin), np.sin(spin)
            fv = axial * dv + shear_y * c - shear_z * s
            fw = axial * dw + shear_y * s + shear_z * c
            thy_mid = 0.5 * (q[i + THETA_Y] + q[j + THETA_Y])
            thz_mid = 0.5 * (q[i + THETA_Z] + q[j + THETA_Z])
            spin_force = 0.5 * h * (shear_y * (gam_z - thy_mid) - shear_z * (gam_y + thz_mid))
            force[i + THETA_X] += spin_force
            force[j + THETA_X] += spin_force
        else:
            fv = axial * dv + shear_y
            fw = axial * dw + shear_z
        my = ei * dthy
        mz = ei * dthz
        force[i + U] -= fu
        force[j + U] += fu
        force[i + V] -= fv
        force[j + V] += fv
        force[i + W] -= fw
        force[j + W] += fw
        force[i + THETA_X] -= torque
        force[j + THETA_X] += torque
        half_z = 0.5 * h * shear_z
        half_y = 0.5 * h * shear_y
        force[i + THETA_Y] += -my + half_z
        force[j + THETA_Y] += my + half_z
        force[i + THETA_Z] += -mz - half_y
        force[j + THETA_Z] += mz - half_y
        energy += h * (
            0.5
            * (
                ea * stretch * stretch
                + ej * stretch * kappa * kappa
                + 0.25 * e_ir4 * kappa**4
                + ei * (dthy * dthy + dthz * dthz)
            )
            + 0.5 * (kga * (gam_y * gam_y + gam_z * gam_z) + gj * kappa * kappa)
        )
    return energy

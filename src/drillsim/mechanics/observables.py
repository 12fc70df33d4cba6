"""Observables of a run: von Mises stress, rate of penetration, drilling efficiency.

- Rate of penetration (paper eq. 23): rop = (1/(t_f − t_0)) ∫ u̇_bit⁺ dt.
- Efficiency (eqs. 12–14): E = ∫P_out dt / ∫P_in dt with
  P_out = u̇_bit⁺ (−F_BR)⁺ + ω_bit⁺ (−T_BR)⁺ and P_in = u̇(0)⁺ F_drive⁺ + θ̇x(0)⁺ T_drive⁺,
  where F_drive = −λ1 and T_drive = −λ4 are the force and torque the drive applies on the
  string (positive when pushing towards the bit and turning it forward).
- Von Mises stress (eq. 24; docs/model.md#observables-mechanicsobservablespy-dynamicsresultpy):
  σ_VM = √(σ_xx² + 3(τ_xy² + τ_xz²)) with
  σ_xx = E ε_xx and τ = G γ from the strain set of model.md §3, maximised over the section
  (inner and outer radius; 16 angles plus the two where bending peaks, refined by a
  golden-section search near the maximum) at the *stress points* of the mesh: the centre
  of every element, where its constant strains are second-order accurate, and, with
  ``recovered`` (the default of the study), every node, with strains recovered from the
  element centres (the mean of the two neighbours inside, linear extrapolation from the
  last two elements at the ends). The peak stress sits at the clamped drive, a node: an
  element-centre value there is first-order in h (2.6 % low at 500 elements, measured by
  the pipeline's mesh check), the recovered one second-order.

Stress point k of a mesh of n elements (k = 0 … 2n) lies at x = k h/2: even k is node
k/2, odd k the centre of element (k − 1)/2.
"""

from __future__ import annotations

import numba
import numpy as np

from drillsim.fe.element import DOFS_PER_NODE, element_strains

N_ANGLES = 16
#: Elements whose sampled maximum is within this fraction of the best are refined.
REFINE_WITHIN = 0.98
GOLDEN = 0.6180339887498949


@numba.njit(cache=True)
def element_strain_measures(q, e, h, literal=False):
    """Strain measures of element e for the stress: a, κ, θy', θz', γy, γz."""
    _, _, _, kappa, dthy, dthz, gam_y, gam_z, stretch = element_strains(q, e, h, literal)
    return stretch, kappa, dthy, dthz, gam_y, gam_z


#: How a stress point's strain measures come from the element centres
#: (:func:`point_elements`): an element's own, extrapolated to an end node, or the mean of
#: the two elements of an interior node.
POINT_OWN, POINT_END, POINT_MEAN = range(3)


@numba.njit(cache=True)
def point_elements(k, n_el):
    """(near, far, kind) of stress point k: the elements whose centres give its strains.

    An element centre (k odd), or the single element of a one-element mesh: its own
    (``POINT_OWN``, far = near); an end node: extrapolated from the two nearest centres
    (``POINT_END``, 1.5 near − 0.5 far); an interior node: the mean of its two elements
    (``POINT_MEAN``).
    """
    if k % 2 == 1:
        return (k - 1) // 2, (k - 1) // 2, POINT_OWN
    node = k // 2
    if n_el == 1:
        return 0, 0, POINT_OWN
    if node == 0:
        return 0, 1, POINT_END
    if node == n_el:
        return n_el - 1, n_el - 2, POINT_END
    return node - 1, node, POINT_MEAN


@numba.njit(cache=True)
def recovered_measures(a, b, kind):
    """The strain measures of a point of ``kind`` from its elements' ``a`` (near), ``b``."""
    if kind == POINT_OWN:
        return a
    if kind == POINT_END:
        return (
            1.5 * a[0] - 0.5 * b[0],
            1.5 * a[1] - 0.5 * b[1],
            1.5 * a[2] - 0.5 * b[2],
            1.5 * a[3] - 0.5 * b[3],
            1.5 * a[4] - 0.5 * b[4],
            1.5 * a[5] - 0.5 * b[5],
        )
    return (
        0.5 * (a[0] + b[0]),
        0.5 * (a[1] + b[1]),
        0.5 * (a[2] + b[2]),
        0.5 * (a[3] + b[3]),
        0.5 * (a[4] + b[4]),
        0.5 * (a[5] + b[5]),
    )


@numba.njit(cache=True)
def point_strain_measures(q, k, h, literal=False):
    """Strain measures at stress point k (see the module docstring): an element centre's
    own, or a node's recovered from the neighbouring element centres."""
    near, far, kind = point_elements(k, q.size // DOFS_PER_NODE - 1)
    a = element_strain_measures(q, near, h, literal)
    if kind == POINT_OWN:
        return a
    return recovered_measures(a, element_strain_measures(q, far, h, literal), kind)


@numba.njit(cache=True)
def _row(measures, e):
    return (
        measures[e, 0],
        measures[e, 1],
        measures[e, 2],
        measures[e, 3],
        measures[e, 4],
        measures[e, 5],
    )


@numba.njit(cache=True)
def _tabled_point_measures(measures, k):
    """:func:`point_strain_measures` from the elements' measures computed once (``measures``,
    shape (n_el, 6)): the same arithmetic, the same numbers."""
    near, far, kind = point_elements(k, measures.shape[0])
    return recovered_measures(_row(measures, near), _row(measures, far), kind)


@numba.njit(cache=True)
def _von_mises_squared(c, s, radius, strains, e2, g2):
    """σ_VM² at the section point R (cos φ, sin φ) = R (c, s), Pa²."""
    stretch, kappa, dthy, dthz, gam_y, gam_z = strains
    y = radius * c
    z = radius * s
    strain = stretch + 0.5 * radius * radius * kappa * kappa - y * dthz + z * dthy
    gxy = gam_y - z * kappa
    gxz = gam_z + y * kappa
    return e2 * strain * strain + g2 * (gxy * gxy + gxz * gxz)


@numba.njit(cache=True)
def section_stress_bound(strains, outer_radius, young_modulus, shear_modulus):
    """Upper bound of σ_VM over the section (Pa), from the triangle inequality.

    With b = √(θy'² + θz'²) and |γ| = √(γy² + γz²), at any point of radius r ≤ R:
    |ε_xx| ≤ |a| + ½R²κ² + R b and |(γxy, γxz)| ≤ |γ| + R|κ|, so
    σ_VM ≤ √(E²(|a| + ½R²κ² + R b)² + 3G²(|γ| + R|κ|)²).
    """
    stretch, kappa, dthy, dthz, gam_y, gam_z = strains
    r = outer_radius
    axial = abs(stretch) + 0.5 * r * r * kappa * kappa + r * np.sqrt(dthy * dthy + dthz * dthz)
    shear = np.sqrt(gam_y * gam_y + gam_z * gam_z) + r * abs(kappa)
    return np.sqrt(
        young_modulus * young_modulus * axial * axial
        + 3.0 * shear_modulus * shear_modulus * shear * shear
    )


@numba.njit(cache=True)
def sampled_section_max(strains, radii, e2, g2, cosines, sines):
    """Best (σ², φ, R) over N_ANGLES angles and the two bending-peak angles per radius."""
    stretch, kappa, dthy, dthz, gam_y, gam_z = strains
    # The bending strain −y θz' + z θy' peaks along ±(−θz', θy').
    bend = np.sqrt(dthy * dthy + dthz * dthz)
    cos_peak, sin_peak = (-dthz / bend, dthy / bend) if bend > 0.0 else (1.0, 0.0)
    best, best_k, best_radius = -1.0, 0, radii[0]
    for radius in radii:
        for k in range(N_ANGLES + 2):
            if k < N_ANGLES:
                c, s = cosines[k], sines[k]
            elif k == N_ANGLES:
                c, s = cos_peak, sin_peak
            else:
                c, s = -cos_peak, -sin_peak
            value = _von_mises_squared(c, s, radius, strains, e2, g2)
            if value > best:
                best, best_k, best_radius = value, k, radius
    if best_k < N_ANGLES:
        phi = 2.0 * np.pi * best_k / N_ANGLES
    else:
        phi = np.arctan2(sin_peak, cos_peak) + np.pi * (best_k - N_ANGLES)
    return best, phi, best_radius


@numba.njit(cache=True)
def refined_section_max(strains, best, phi, radius, e2, g2):
    """Golden-section refinement of σ² in [φ − 2π/N, φ + 2π/N] (to 1e-4 rad)."""
    half = 2.0 * np.pi / N_ANGLES
    a, b = phi - half, phi + half
    c = b - GOLDEN * (b - a)
    d = a + GOLDEN * (b - a)
    fc = _von_mises_squared(np.cos(c), np.sin(c), radius, strains, e2, g2)
    fd = _von_mises_squared(np.cos(d), np.sin(d), radius, strains, e2, g2)
    while b - a > 1e-4:
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - GOLDEN * (b - a)
            fc = _von_mises_squared(np.cos(c), np.sin(c), radius, strains, e2, g2)
        else:
            a, c, fc = c, d, fd
            d = a + GOLDEN * (b - a)
            fd = _von_mises_squared(np.cos(d), np.sin(d), radius, strains, e2, g2)
    return max(best, fc, fd)


@numba.njit(cache=True)
def max_von_mises(
    q, h, young_modulus, shear_modulus, radii, element_stress, literal=False, recovered=False
):
    """Maximum von Mises stress over every stress point (Pa).

    Each section is sampled at the inner and outer radius (the stress is largest on the
    surfaces), N_ANGLES angles and the two angles where the bending strain peaks; the
    elements within REFINE_WITHIN of the best are then refined by a golden-section search
    in angle around their best sample (the torsion × transverse-shear cross term moves the
    peak off the sampled angles). The returned maximum is thus exact to
    ~1e-8 relative; ``element_stress`` holds refined values for those elements and sampled
    ones (low by at most 0.7 %, measured against dense sweeps) for the others.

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
        Output: the section maximum at each element centre, Pa.
    literal : bool
        The literal shear strains of eq. 1 (model.md §2).
    recovered : bool
        Also the nodes, with recovered strains (module docstring).

    Returns
    -------
    (float, int)
        The maximum over the stress points and the stress point k where it occurs
        (x = k h / 2).
    """
    n_el = q.shape[0] // 6 - 1
    n_points = 2 * n_el + 1
    e2 = young_modulus * young_modulus
    g2 = 3.0 * shear_modulus * shear_modulus
    cosines = np.cos(2.0 * np.pi * np.arange(N_ANGLES) / N_ANGLES)
    sines = np.sin(2.0 * np.pi * np.arange(N_ANGLES) / N_ANGLES)
    sampled_best = 0.0
    values = np.zeros(n_points)
    angles = np.empty(n_points)
    radius_of = np.empty(n_points)
    for k in range(n_points):
        if not recovered and k % 2 == 0:
            continue
        values[k], angles[k], radius_of[k] = sampled_section_max(
            point_strain_measures(q, k, h, literal), radii, e2, g2, cosines, sines
        )
        sampled_best = max(sampled_best, values[k])
    threshold = (REFINE_WITHIN**2) * sampled_best
    best = 0.0
    where = 1
    for k in range(n_points):
        if not recovered and k % 2 == 0:
            continue
        value = values[k]
        if value >= threshold:
            value = refined_section_max(
                point_strain_measures(q, k, h, literal), value, angles[k], radius_of[k], e2, g2
            )
        value = np.sqrt(value)
        if k % 2 == 1:
            element_stress[(k - 1) // 2] = value
        if value > best:
            best = value
            where = k
    return best, where


@numba.njit(cache=True)
def running_max_von_mises(q, h, young, shear, radii, running, literal=False, recovered=False):
    """Largest section von Mises stress over the stress points that can beat ``running`` (Pa).

    Points whose upper bound (:func:`section_stress_bound`) is
    below ``running`` are skipped; the others are evaluated as
    :func:`max_von_mises` does (sampled, and refined within 2 % of the
    best sample), so the running maximum over time is the same. Returns (σ, point k),
    σ ≤ 0 when no point can beat ``running``.
    """
    n_el = q.size // DOFS_PER_NODE - 1
    n_points = 2 * n_el + 1
    e2 = young * young
    g2 = 3.0 * shear * shear
    cosines = np.cos(2.0 * np.pi * np.arange(N_ANGLES) / N_ANGLES)
    sines = np.sin(2.0 * np.pi * np.arange(N_ANGLES) / N_ANGLES)
    running2 = running * running
    # Each element's strain measures once (a node's come from two elements).
    measures = np.empty((n_el, 6))
    for e in range(n_el):
        row = element_strain_measures(q, e, h, literal)
        for c in range(6):
            measures[e, c] = row[c]
    best_sampled = 0.0
    candidates = np.empty(n_points, dtype=np.int64)
    sampled = np.empty(n_points)
    angle = np.empty(n_points)
    radius = np.empty(n_points)
    n_cand = 0
    for e in range(n_points):
        if not recovered and e % 2 == 0:
            continue
        strains = _tabled_point_measures(measures, e)
        if section_stress_bound(strains, radii[1], young, shear) ** 2 < running2:
            continue
        value, phi, rad = sampled_section_max(strains, radii, e2, g2, cosines, sines)
        candidates[n_cand] = e
        sampled[n_cand] = value
        angle[n_cand] = phi
        radius[n_cand] = rad
        n_cand += 1
        best_sampled = max(best_sampled, value)
    threshold = (REFINE_WITHIN**2) * best_sampled
    best = -1.0
    where = -1
    for k in range(n_cand):
        value = sampled[k]
        if value < threshold:
            continue
        e = candidates[k]
        value = np.sqrt(
            refined_section_max(
                _tabled_point_measures(measures, e), value, angle[k], radius[k], e2, g2
            )
        )
        if value > best:
            best = value
            where = e
    return best, where


@numba.njit(cache=True)
def output_power(bit_velocity, bit_speed, bit_force, bit_torque):
    """P_out = u̇_bit⁺ (−F_BR)⁺ + ω_bit⁺ (−T_BR)⁺, W (eq. 13); the formula the integrator's
    efficiency integrates (:func:`drillsim.dynamics.records.rates`)."""
    return max(bit_velocity, 0.0) * max(-bit_force, 0.0) + max(bit_speed, 0.0) * max(
        -bit_torque, 0.0
    )


@numba.njit(cache=True)
def input_power(drive_velocity, drive_speed, drive_force, drive_torque):
    """P_in = u̇(0)⁺ F_drive⁺ + θ̇x(0)⁺ T_drive⁺, W (eq. 14, F_drive = −λ1, T_drive = −λ4);
    the formula the integrator's efficiency integrates."""
    return max(drive_velocity, 0.0) * max(drive_force, 0.0) + max(drive_speed, 0.0) * max(
        drive_torque, 0.0
    )

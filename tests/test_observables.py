"""Observables: the von Mises maximum over the section, powers (paper eqs. 13–14, 24)."""

import numpy as np
import pytest

from drillsim.mechanics.observables import (
    input_power,
    max_von_mises,
    output_power,
    running_max_von_mises,
)

E, G = 203e9, 78.08e9
RADII = np.array([0.05, 0.08])


def dense_maximum(q, h):
    """σ_VM maximised over a fine polar grid of the annulus, element by element."""
    best = 0.0
    for e in range(q.size // 6 - 1):
        i, j = 6 * e, 6 * e + 6
        du, dv, dw, kappa, dthy, dthz = ((q[j + f] - q[i + f]) / h for f in range(6))
        gam_y = dv - 0.5 * (q[i + 5] + q[j + 5])
        gam_z = dw + 0.5 * (q[i + 4] + q[j + 4])
        stretch = du + 0.5 * (du * du + dv * dv + dw * dw)
        radius = np.linspace(RADII[0], RADII[1], 13)[:, None]
        phi = np.linspace(0.0, 2.0 * np.pi, 20001)[None, :]
        y, z = radius * np.cos(phi), radius * np.sin(phi)
        strain = stretch + 0.5 * radius**2 * kappa**2 - y * dthz + z * dthy
        sigma = np.sqrt(
            (E * strain) ** 2 + 3 * G**2 * ((gam_y - z * kappa) ** 2 + (gam_z + y * kappa) ** 2)
        )
        best = max(best, sigma.max())
    return best


def test_maximum_matches_a_dense_sweep_of_the_section():
    rng = np.random.default_rng(7)
    for _ in range(20):
        n_nodes = 9
        q = np.zeros(6 * n_nodes)
        for field, scale in enumerate((1e-4, 2e-3, 2e-3, 0.02, 3e-3, 3e-3)):
            q[field::6] = rng.normal(0.0, scale, n_nodes)
        q[3::6] = np.cumsum(q[3::6])
        stress = np.zeros(n_nodes - 1)
        value, point = max_von_mises(q, 0.2, E, G, RADII, stress)
        assert value == pytest.approx(dense_maximum(q, 0.2), rel=1e-7)
        assert point % 2 == 1 and stress[(point - 1) // 2] == value  # an element centre


def test_pure_cases_against_beam_formulas():
    n_nodes, h = 3, 0.5
    # Bending about y with curvature θy' = 1e-3 1/m: σ = E (R_ext κ + w'²/2), the second
    # term the stretch of the rotated fibre (w' = −0.75e-3 in the second element).
    q = np.zeros(6 * n_nodes)
    x = h * np.arange(n_nodes)
    q[4::6] = 1e-3 * x
    q[2::6] = -0.5e-3 * x**2  # w' = −θy at element midpoints: no shear
    value, _ = max_von_mises(q, h, E, G, RADII, np.zeros(n_nodes - 1))
    assert value == pytest.approx(E * (0.08 * 1e-3 + 0.5 * 0.75e-3**2), rel=1e-9)
    # Pure torsion: twist rate κ: τ = G R κ, σ_VM = √3 τ, plus the tiny E R²κ²/2 term.
    q = np.zeros(6 * n_nodes)
    kappa = 1e-3
    q[3::6] = kappa * h * np.arange(n_nodes)
    value, _ = max_von_mises(q, h, E, G, RADII, np.zeros(n_nodes - 1))
    expected = np.sqrt((E * 0.5 * 0.08**2 * kappa**2) ** 2 + 3 * (G * 0.08 * kappa) ** 2)
    assert value == pytest.approx(expected, rel=1e-9)


def test_powers_take_positive_parts():
    # P_out = u̇⁺(−F)⁺ + ω⁺(−T)⁺: a bit off the rock or spinning backwards gives nothing.
    assert output_power(0.01, 6.0, -2e4, -1e3) == pytest.approx(0.01 * 2e4 + 6.0 * 1e3)
    assert output_power(-0.01, -6.0, -2e4, -1e3) == 0.0
    assert input_power(0.01, 6.0, 5e4, -10.0) == pytest.approx(0.01 * 5e4)


@pytest.mark.parametrize("recovered", [False, True])
def test_running_maximum_of_the_integrator_is_the_verified_section_maximum(recovered):
    # The step loop uses running_max_von_mises (points skipped by the bound); from zero it
    # must give max_von_mises's value and point, and it must skip nothing that matters.
    rng = np.random.default_rng(7)
    n_nodes = 41
    q = 1e-3 * rng.standard_normal(6 * n_nodes)
    q[3::6] = np.cumsum(2e-3 * rng.standard_normal(n_nodes))
    args = (q, 0.2, E, G, RADII)
    value, point = max_von_mises(*args, np.zeros(n_nodes - 1), False, recovered)
    running, where = running_max_von_mises(*args, 0.0, False, recovered)
    assert (running, where) == (value, point)
    assert running_max_von_mises(*args, 0.999 * value, False, recovered) == (value, point)
    assert running_max_von_mises(*args, 1.001 * value, False, recovered)[0] <= 1.001 * value


def _clamped_bending(n_elements, length=2.0):
    """A cantilever's bending under a uniform load: curvature θy' = c (L − x)², w' = −θy."""
    h = length / n_elements
    x = h * np.arange(n_elements + 1)
    q = np.zeros(6 * (n_elements + 1))
    c = 1e-4
    q[4::6] = -c * ((length - x) ** 3 - length**3) / 3.0  # θy with θy(0) = 0
    # w' = −θy at every element midpoint (no shear): integrate the midpoint values.
    mid = 0.5 * (q[4::6][1:] + q[4::6][:-1])
    q[2::6] = np.concatenate([[0.0], -np.cumsum(mid) * h])
    return q, h, c * length**2  # the clamp's curvature


def test_recovered_nodes_hold_the_clamp_stress_to_second_order():
    # The largest bending stress of a cantilever is at the clamp (a node): element centres
    # see it at x = h/2, first order in h; the recovered nodal strains, second order.
    errors = {False: [], True: []}
    for n in (8, 16, 32, 64):
        q, h, curvature = _clamped_bending(n)
        exact = E * 0.08 * curvature
        for recovered in (False, True):
            value, point = max_von_mises(q, h, E, G, RADII, np.zeros(n), False, recovered)
            errors[recovered].append(abs(value / exact - 1.0))
            if recovered:
                assert point == 0  # the clamp
    centres = np.log2(np.array(errors[False][:-1]) / np.array(errors[False][1:]))
    nodes = np.log2(np.array(errors[True][:-1]) / np.array(errors[True][1:]))
    assert np.all(np.abs(centres - 1.0) < 0.1)  # first order
    assert np.all(nodes > 1.9)  # second order
    assert errors[True][-1] < 1e-3 < errors[False][-1]

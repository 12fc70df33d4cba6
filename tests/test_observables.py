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
        value, element = max_von_mises(q, 0.2, E, G, RADII, stress)
        assert value == pytest.approx(dense_maximum(q, 0.2), rel=1e-7)
        assert stress[element] == value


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


def test_running_maximum_of_the_integrator_is_the_verified_section_maximum():
    # The step loop uses running_max_von_mises (elements skipped by the bound); from zero it
    # must give max_von_mises's value and element, and it must skip nothing that matters.
    rng = np.random.default_rng(7)
    n_nodes = 41
    q = 1e-3 * rng.standard_normal(6 * n_nodes)
    q[3::6] = np.cumsum(2e-3 * rng.standard_normal(n_nodes))
    value, element = max_von_mises(q, 0.2, E, G, RADII, np.zeros(n_nodes - 1))
    running, where = running_max_von_mises(q, 0.2, E, G, RADII, 0.0)
    assert (running, where) == (value, element)
    assert running_max_von_mises(q, 0.2, E, G, RADII, 0.999 * value) == (value, element)
    assert running_max_von_mises(q, 0.2, E, G, RADII, 1.001 * value)[0] <= 1.001 * value

"""The Timoshenko element: symmetry, rigid-body modes, thin-beam limit, mesh convergence,
and the nonlinear internal force against [K] and against its strain energy."""

import numpy as np
import pytest
import scipy.linalg as la
from scipy.optimize import brentq

from drillsim.config import ModelParameters
from drillsim.fe.assembly import assemble_matrix, build_finite_element_model
from drillsim.fe.element import (
    THETA_X,
    THETA_Y,
    THETA_Z,
    Section,
    U,
    V,
    W,
    element_mass,
    element_stiffness,
    internal_force,
)
from drillsim.fe.reduction import natural_modes

PAPER = ModelParameters()
SECTION = Section.from_parameters(PAPER)
H = 0.2  # m, the paper's element length


def pipe(length, outer_radius, n_elements, inner_fraction=0.5):
    """A pipe model of the given geometry (borehole 20 % wider than the pipe)."""
    return ModelParameters.from_dict(
        {
            "length": length,
            "outer_radius": outer_radius,
            "inner_radius": inner_fraction * outer_radius,
            "borehole_radius": 1.2 * outer_radius,
            "n_elements": n_elements,
        }
    )


def first_bending_hz(parameters):
    fe = build_finite_element_model(parameters)
    omega2, _ = natural_modes(fe, 2)  # the lowest mode of the default BCs is bending
    return np.sqrt(omega2[0]) / (2 * np.pi)


def euler_bernoulli_first_hz(p):
    beta_l = brentq(lambda b: np.tan(b) - np.tanh(b), 3.5, 4.2, xtol=1e-14)  # clamped–pinned
    return (
        beta_l**2
        / (2 * np.pi * p.length**2)
        * np.sqrt(p.young_modulus * p.second_moment / (p.density * p.area))
    )


def rigid_body_vectors(h):
    """The 3 translations and 3 small rigid rotations of an element on [0, h] (12 × 6)."""
    x = (0.0, h)
    vectors = np.zeros((12, 6))
    for node in range(2):
        a = 6 * node
        vectors[a + U, 0] = vectors[a + V, 1] = vectors[a + W, 2] = 1.0
        vectors[a + THETA_X, 3] = 1.0
        # rotation about y: w = −x θ, θy = θ (so γz = w' + θy = 0);
        vectors[a + W, 4], vectors[a + THETA_Y, 4] = -x[node], 1.0
        # rotation about z: v = x θ, θz = θ (so γy = v' − θz = 0).
        vectors[a + V, 5], vectors[a + THETA_Z, 5] = x[node], 1.0
    return vectors


# --------------------------------------------------------------------- element matrices


@pytest.mark.parametrize("h", [H, 1.0, 5.0])
def test_element_matrices_are_symmetric_and_mass_is_positive(h):
    k, m = element_stiffness(SECTION, h), element_mass(SECTION, h)
    np.testing.assert_array_equal(k, k.T)
    np.testing.assert_array_equal(m, m.T)
    assert la.eigvalsh(m).min() > 0.0
    assert la.eigvalsh(k).min() > -1e-9 * la.eigvalsh(k).max()


@pytest.mark.parametrize("h", [H, 1.0, 5.0])
def test_free_element_has_exactly_the_six_rigid_body_modes(h):
    k = element_stiffness(SECTION, h)
    values, vectors = la.eigh(k)
    relative = np.abs(values) / np.abs(values).max()
    assert np.sum(relative < 1e-9) == 6, relative
    assert np.sort(relative)[6] > 1e-6  # the 7th is clearly a deformation mode
    null_space = vectors[:, np.argsort(relative)[:6]]
    rigid = rigid_body_vectors(h)
    # Each rigid motion is strain free and lies in the computed null space (so the two
    # 6-dimensional spaces coincide).
    np.testing.assert_allclose(k @ rigid, 0.0, atol=1e-9 * np.abs(values).max())
    projected = null_space @ (null_space.T @ rigid)
    np.testing.assert_allclose(projected, rigid, atol=1e-9 * np.abs(rigid).max())
    assert np.linalg.matrix_rank(rigid) == 6


# ------------------------------------------------------------------- Timoshenko → E–B


def test_thin_beam_limit_tends_to_euler_bernoulli():
    # Fixed mesh (L = 10 m, 200 elements), pipe radius decreasing: the FE frequency must
    # approach the Euler–Bernoulli one. A shear-locking element would stiffen instead.
    ratios = [0.05, 0.02, 0.01, 0.005, 0.002]  # R_ext / L
    errors = []
    for ratio in ratios:
        p = pipe(10.0, ratio * 10.0, 200)
        errors.append(abs(first_bending_hz(p) / euler_bernoulli_first_hz(p) - 1.0))
    assert np.all(np.diff(errors) < 0), errors
    assert errors[-1] < 1e-3, errors


def test_mesh_convergence_is_second_order():
    # A moderately slender pipe (L/R_ext = 20): converges to the Timoshenko solution.
    length = 2.0
    reference = first_bending_hz(pipe(length, 0.1, 1024))
    counts = [4, 8, 16, 32, 64]
    errors = np.array(
        [abs(first_bending_hz(pipe(length, 0.1, n)) - reference) / reference for n in counts]
    )
    assert np.all(np.diff(errors) < 0), errors
    slope, _ = np.polyfit(np.log(length / np.array(counts)), np.log(errors), 1)
    assert slope == pytest.approx(2.0, abs=0.3), (slope, errors)


# ---------------------------------------------------------------- nonlinear internal force


def small_mesh(n_elements):
    p = ModelParameters.from_dict({"n_elements": n_elements, "length": float(n_elements)})
    return build_finite_element_model(p)  # h = 1 m, paper section


def force_and_energy(fe, q):
    force = np.empty_like(q)
    energy = internal_force(q, fe.element_length, fe.section.as_array(), force)
    return force, energy


def test_internal_force_linear_limit_equals_stiffness():
    fe = build_finite_element_model(ModelParameters.from_dict({"n_elements": 40, "length": 8.0}))
    rng = np.random.default_rng(2)
    q = 1e-9 * rng.standard_normal(fe.n_dofs)  # gradients ~1e-8: nonlinear terms ~1e-8 relative
    force, energy = force_and_energy(fe, q)
    linear = fe.stiffness @ q
    assert np.linalg.norm(force - linear) < 1e-6 * np.linalg.norm(linear)
    assert energy == pytest.approx(0.5 * q @ linear, rel=1e-6)
    # The assembled [K] is also the same as the explicit element loop.
    k_again = assemble_matrix(element_stiffness(fe.section, fe.element_length), 40)
    assert abs(k_again - fe.stiffness).max() == 0.0


def random_moderate_state(fe, rng):
    """Displacements with gradients ~1e-2 and twist ~1 rad/m: the nonlinear terms matter."""
    n = fe.n_nodes
    q = np.zeros(fe.n_dofs)
    q[U::6] = 1e-2 * rng.standard_normal(n)
    q[V::6] = 3e-2 * rng.standard_normal(n)
    q[W::6] = 3e-2 * rng.standard_normal(n)
    q[THETA_X::6] = 1.0 * rng.standard_normal(n)
    q[THETA_Y::6] = 1e-2 * rng.standard_normal(n)
    q[THETA_Z::6] = 1e-2 * rng.standard_normal(n)
    return q


def central_difference_gradient(fe, q, step_of_dof):
    gradient = np.empty_like(q)
    for i in range(q.size):
        e = np.zeros_like(q)
        e[i] = step_of_dof[i]
        _, up = force_and_energy(fe, q + e)
        _, down = force_and_energy(fe, q - e)
        gradient[i] = (up - down) / (2 * step_of_dof[i])
    return gradient


def test_internal_force_is_the_gradient_of_the_strain_energy():
    fe = small_mesh(5)
    rng = np.random.default_rng(7)
    q = random_moderate_state(fe, rng)
    force, _ = force_and_energy(fe, q)
    steps = 1e-6 * np.maximum(np.abs(q), 1e-3)
    gradient = central_difference_gradient(fe, q, steps)
    np.testing.assert_allclose(gradient, force, rtol=1e-6, atol=1e-7 * np.abs(force).max())
    # The nonlinear part alone (f − Kq) is the gradient of U − ½ qᵀKq, checked at its own
    # scale so that an error in a small nonlinear term cannot hide behind [K] q.
    nonlinear = force - fe.stiffness @ q
    nonlinear_gradient = gradient - fe.stiffness @ q
    assert np.abs(nonlinear).max() > 1e-3 * np.abs(force).max()  # the test has teeth
    np.testing.assert_allclose(nonlinear_gradient, nonlinear, atol=1e-4 * np.abs(nonlinear).max())


def test_rigid_translation_and_spin_are_strain_free():
    fe = small_mesh(6)
    for shift in (
        fe.rigid_translation(),
        fe.rigid_spin(),
        3.0 * fe.rigid_translation() + 250.0 * fe.rigid_spin(),
    ):
        force, energy = force_and_energy(fe, shift)
        assert energy == 0.0
        np.testing.assert_array_equal(force, 0.0)
    # Objectivity of the strain set: spinning a deformed pipe as a whole (θx + c at every
    # node) changes neither its internal force nor its energy (model.md §3).
    q = random_moderate_state(fe, np.random.default_rng(11))
    force, energy = force_and_energy(fe, q)
    spun_force, spun_energy = force_and_energy(fe, q + 40.0 * fe.rigid_spin())
    np.testing.assert_allclose(spun_force, force, rtol=1e-9, atol=1e-9 * np.abs(force).max())
    assert spun_energy == pytest.approx(energy, rel=1e-9)


# --------------------------------------------------------------------------------------
# Strain measure switch (model.strain_measure, issue 10).


def _bent_pipe(measure):
    from drillsim.fe.assembly import build_finite_element_model

    p = ModelParameters.from_dict({"n_elements": 50, "length": 10.0, "strain_measure": measure})
    fe = build_finite_element_model(p)
    q = np.zeros(fe.n_dofs)
    amplitude = 0.01
    q[1::6] = amplitude * np.sin(np.pi * fe.x / p.length)  # v
    q[5::6] = amplitude * np.pi / p.length * np.cos(np.pi * fe.x / p.length)  # θz ≈ v'
    return fe, q


@pytest.mark.parametrize("spin", [0.3, 1.0, 2.5])
def test_objective_strains_keep_the_energy_of_a_spun_bent_pipe(spin):
    fe, q = _bent_pipe("objective")
    force = np.zeros(fe.n_dofs)
    before = internal_force(q, fe.element_length, fe.section.as_array(), force)
    spun = q.copy()
    spun[3::6] = spin
    after = internal_force(spun, fe.element_length, fe.section.as_array(), force)
    assert after == pytest.approx(before, rel=1e-12)


@pytest.mark.parametrize("spin", [0.3, 1.0, 2.5])
def test_literal_strains_change_the_shear_energy_as_eq1_predicts(spin):
    fe, q = _bent_pipe("literal")
    force = np.zeros(fe.n_dofs)
    before = internal_force(q, fe.element_length, fe.section.as_array(), force)
    spun = q.copy()
    spun[3::6] = spin
    after = internal_force(spun, fe.element_length, fe.section.as_array(), force)
    # γy = v' cos φ − θz, γz = −v' sin φ at every element midpoint (eq. 1 literally).
    h = fe.element_length
    dv = np.diff(q[1::6]) / h
    theta_z = 0.5 * (q[5::6][1:] + q[5::6][:-1])
    literal = (dv * np.cos(spin) - theta_z) ** 2 + (dv * np.sin(spin)) ** 2
    objective = (dv - theta_z) ** 2
    expected = 0.5 * fe.section.kga * h * np.sum(literal - objective)
    assert after - before == pytest.approx(expected, rel=1e-9)
    assert after - before > 100.0  # J: spinning pumps energy into shear


def test_literal_internal_force_is_the_gradient_of_its_energy():
    fe, q = _bent_pipe("literal")
    rng = np.random.default_rng(3)
    q[3::6] = 0.7 + 0.01 * rng.standard_normal(fe.n_nodes)
    q[2::6] = 0.003 * np.cos(np.pi * fe.x / fe.x[-1])
    force = np.zeros(fe.n_dofs)
    internal_force(q, fe.element_length, fe.section.as_array(), force)
    scratch = np.zeros(fe.n_dofs)
    for dof in (6 * 10 + 1, 6 * 10 + 2, 6 * 10 + 3, 6 * 20 + 4, 6 * 20 + 5):
        step = 1e-7
        plus, minus = q.copy(), q.copy()
        plus[dof] += step
        minus[dof] -= step
        numeric = (
            internal_force(plus, fe.element_length, fe.section.as_array(), scratch)
            - internal_force(minus, fe.element_length, fe.section.as_array(), scratch)
        ) / (2 * step)
        assert force[dof] == pytest.approx(numeric, rel=1e-5, abs=1e-3), dof


def test_strain_measures_agree_without_spin():
    fe_o, q = _bent_pipe("objective")
    fe_l, _ = _bent_pipe("literal")
    f_o, f_l = np.zeros(fe_o.n_dofs), np.zeros(fe_l.n_dofs)
    assert internal_force(q, fe_o.element_length, fe_o.section.as_array(), f_o) == internal_force(
        q, fe_l.element_length, fe_l.section.as_array(), f_l
    )
    np.testing.assert_array_equal(f_o, f_l)

"""Natural frequencies against analytic beam theory, and the reduced basis Φ.

Analytic values (computed here, not copied): with all of node 0 held and v = w = 0 at the
bit, the axial and torsional problems are fixed–free bars and bending is a clamped–pinned
beam in each of the planes x–y and x–z.
"""

import functools

import numpy as np
import pytest
from scipy.optimize import brentq

from drillsim.config import ModelParameters, ReducedBasisSettings
from drillsim.fe.assembly import build_finite_element_model
from drillsim.fe.reduction import mode_kind, natural_modes, reduced_basis, static_correction

GEOMETRIES = {
    "paper": {},  # L = 100 m, R_int 0.05, R_ext 0.08, 500 elements
    "short": {
        "length": 30.0,
        "inner_radius": 0.03,
        "outer_radius": 0.06,
        "borehole_radius": 0.07,
        "n_elements": 150,
    },
}
RELATIVE_TOLERANCE = 5e-3  # 0.5 %


def fixed_free_frequencies(length, wave_speed, count):
    """f_n = (2n − 1)/(4L) c, Hz (c = √(E/ρ) axial, √(G/ρ) torsion)."""
    n = np.arange(1, count + 1)
    return (2 * n - 1) / (4.0 * length) * wave_speed


def clamped_pinned_frequencies(p: ModelParameters, count):
    """Euler–Bernoulli f_n = (β_n L)² / (2π L²) √(EI/ρA), tan(βL) = tanh(βL)."""
    roots = []
    for n in range(1, count + 1):
        # The n-th root lies in ((n + 1/4)π − 0.5, (n + 1/4)π + 0.5): tan − tanh changes sign
        # once there and the bracket avoids the poles of tan at (n + 1/2)π.
        centre = (n + 0.25) * np.pi
        roots.append(
            brentq(lambda b: np.tan(b) - np.tanh(b), centre - 0.5, centre + 0.5, xtol=1e-14)
        )
    beta_l = np.array(roots)
    return (
        beta_l**2
        / (2 * np.pi * p.length**2)
        * np.sqrt(p.young_modulus * p.second_moment / (p.density * p.area))
    )


@functools.cache
def compute_modes(geometry: str):
    """Every natural mode up to just beyond the 3rd axial one, with kinds."""
    p = ModelParameters.from_dict(GEOMETRIES[geometry])
    fe = build_finite_element_model(p)
    third_axial = fixed_free_frequencies(p.length, np.sqrt(p.young_modulus / p.density), 3)[-1]
    omega2, shapes = natural_modes(fe, count=48, cutoff_hz=1.05 * third_axial)
    frequencies = np.sqrt(omega2) / (2 * np.pi)
    kinds = np.array([mode_kind(fe, shapes[:, j]) for j in range(shapes.shape[1])])
    return p, frequencies, kinds


@pytest.fixture(params=list(GEOMETRIES), ids=list(GEOMETRIES))
def modes(request):
    return compute_modes(request.param)


def test_beta_roots_are_the_known_values():
    # Guard on the analytic reference itself (β_n L of a clamped–pinned beam).
    p = ModelParameters()
    f = clamped_pinned_frequencies(p, 2)
    beta_l = np.sqrt(
        f
        * 2
        * np.pi
        * p.length**2
        / np.sqrt(p.young_modulus * p.second_moment / (p.density * p.area))
    )
    np.testing.assert_allclose(beta_l, [3.926602, 7.068583], rtol=1e-6)


def test_axial_frequencies(modes):
    p, frequencies, kinds = modes
    fe_values = frequencies[kinds == "axial"][:3]
    exact = fixed_free_frequencies(p.length, np.sqrt(p.young_modulus / p.density), 3)
    assert fe_values.size == 3
    np.testing.assert_allclose(fe_values, exact, rtol=RELATIVE_TOLERANCE)


def test_torsional_frequencies(modes):
    p, frequencies, kinds = modes
    fe_values = frequencies[kinds == "torsional"][:3]
    exact = fixed_free_frequencies(p.length, np.sqrt(p.shear_modulus / p.density), 3)
    assert fe_values.size == 3
    np.testing.assert_allclose(fe_values, exact, rtol=RELATIVE_TOLERANCE)


def test_bending_frequencies_come_in_pairs_and_match_euler_bernoulli(modes):
    p, frequencies, kinds = modes
    bending = frequencies[kinds == "bending"][:8]
    # y and z planes are identical: each value twice.
    np.testing.assert_allclose(bending[0::2], bending[1::2], rtol=1e-8)
    np.testing.assert_allclose(
        bending[0::2], clamped_pinned_frequencies(p, 4), rtol=RELATIVE_TOLERANCE
    )


def test_paper_check_values():
    # model.md §8 lists the lowest modes of the paper geometry (3 significant digits).
    _, frequencies, kinds = compute_modes("paper")
    np.testing.assert_allclose(frequencies[kinds == "torsional"][:3], [7.86, 23.6, 39.3], rtol=3e-3)
    np.testing.assert_allclose(frequencies[kinds == "axial"][:3], [12.67, 38.0, 63.4], rtol=3e-3)
    np.testing.assert_allclose(
        frequencies[kinds == "bending"][0:8:2], [0.0587, 0.190, 0.397, 0.678], rtol=3e-3
    )


# ------------------------------------------------------------------------ reduced basis


@pytest.fixture(scope="module")
def paper_model():
    return build_finite_element_model(ModelParameters())


def assert_orthonormal(fe, basis):
    phi = basis.vectors
    mass = phi.T @ (fe.mass @ phi)
    stiffness = phi.T @ (fe.stiffness @ phi)
    np.testing.assert_array_less(np.abs(mass - np.eye(basis.size)), 1e-10)
    scale = basis.omega_squared.max()
    np.testing.assert_array_less(np.abs(stiffness - np.diag(basis.omega_squared)) / scale, 1e-10)
    modes = basis.omega_squared[[k != "static-correction" for k in basis.kinds]]
    assert np.all(np.diff(modes) > -1e-9 * modes[1:])  # ascending, up to y/z pair ties


# The paper's 49 modes.
PAPER_BASIS = ReducedBasisSettings(
    n_modes=49, static_corrections=(), axial_torsional_cutoff_hz=None
)


def test_paper_basis_has_49_orthonormal_modes(paper_model):
    basis = reduced_basis(paper_model, PAPER_BASIS)
    assert basis.size == 49
    assert basis.vectors.shape == (paper_model.n_dofs, 49)
    assert_orthonormal(paper_model, basis)
    assert np.all(basis.vectors[paper_model.fixed_dofs] == 0.0)
    # The paper's 49 modes: 47 bending, the 1st torsional (7.86 Hz) and 1st axial (12.7 Hz);
    # the 2nd torsional (23.6 Hz) lies just above the 49th mode (22.1 Hz).
    assert basis.kinds.count("axial") == 1 and basis.kinds.count("torsional") == 1
    assert 22.0 < basis.frequencies_hz[-1] < 23.5


def test_default_basis_is_49_modes_the_bit_modes_and_4_static_corrections(paper_model):
    default = ModelParameters().reduced_basis
    assert default.n_modes == 49
    assert default.axial_torsional_cutoff_hz == 160.0
    assert default.static_corrections == (
        "bit_force",
        "bit_torque",
        "uniform_axial",
        "uniform_torque",
    )
    basis = reduced_basis(paper_model, default)
    lowest = reduced_basis(
        paper_model,
        ReducedBasisSettings(n_modes=49, static_corrections=(), axial_torsional_cutoff_hz=None),
    )
    # The 49 lowest + every axial (12.67 (2n - 1) Hz) and torsional (7.86 (2n - 1) Hz) mode
    # below 160 Hz not among them (6 axial, 10 torsional in all) + 4 corrections: the
    # 67 vectors of docs/model.md, "The accuracy decision".
    assert basis.kinds.count("axial") == 6 and basis.kinds.count("torsional") == 10
    extra = 6 + 10 - lowest.kinds.count("axial") - lowest.kinds.count("torsional")
    assert basis.size == 49 + extra + 4 == 67
    modes = np.array([k != "static-correction" for k in basis.kinds])
    assert np.all(np.diff(basis.frequencies_hz[modes]) > -1e-9)  # modes in spectral order
    # (ARPACK's iterates depend on the request size: equal to round-off.)
    scale = np.abs(lowest.vectors).max()
    np.testing.assert_allclose(basis.vectors[:, :49], lowest.vectors, rtol=0, atol=1e-9 * scale)
    assert np.all(basis.frequencies_hz[49 : 49 + extra] < 160.0)
    assert basis.kinds[-4:] == ("static-correction",) * 4
    # The paper's 49 modes are the first 49 of them.
    np.testing.assert_allclose(
        basis.vectors[:, :49],
        reduced_basis(paper_model, PAPER_BASIS).vectors,
        rtol=0,
        atol=1e-9 * scale,
    )


def test_static_corrections_are_orthonormal_and_span_their_loads(paper_model):
    names = ("bit_force", "bit_torque", "uniform_axial", "uniform_torque")
    basis = reduced_basis(
        paper_model,
        ReducedBasisSettings(n_modes=49, static_corrections=names, axial_torsional_cutoff_hz=None),
    )
    assert basis.size == 53
    assert_orthonormal(paper_model, basis)
    assert np.all(basis.vectors[paper_model.fixed_dofs] == 0.0)
    modes_only = reduced_basis(paper_model, PAPER_BASIS)
    mass = paper_model.mass
    for name in names:
        response = static_correction(paper_model, name)

        def residual(phi, response=response):
            rest = response - phi @ (phi.T @ (mass @ response))
            return np.sqrt(rest @ (mass @ rest) / (response @ (mass @ response)))

        # The modes alone miss part of each static response (12 % for the bit loads); the
        # augmented basis holds it.
        assert residual(modes_only.vectors) > 0.01, name
        assert residual(basis.vectors) < 1e-10, name


def test_uniform_axial_correction_is_the_bar_under_uniform_load(paper_model):
    # u(x) = (x L − x²/2)/EA for a fixed–free bar under a unit load per length.
    p = paper_model.parameters
    response = static_correction(paper_model, "uniform_axial")
    x = paper_model.x
    expected = (x * p.length - 0.5 * x**2) / (p.young_modulus * p.area)
    np.testing.assert_allclose(response[0::6], expected, rtol=1e-9, atol=1e-20)


def test_cutoff_selects_every_mode_below_it(paper_model):
    # Below 23 Hz: 48 bending (24 complete y/z pairs), the 1st torsional and the 1st axial.
    # (n_modes = 49 therefore keeps only one mode of the 22.09 Hz pair.)
    only = {"static_corrections": (), "axial_torsional_cutoff_hz": None}
    basis = reduced_basis(paper_model, ReducedBasisSettings(cutoff_hz=23.0, **only))
    assert np.all(basis.frequencies_hz < 23.0)
    assert basis.size == 50
    assert basis.kinds.count("bending") == 48
    bending = basis.frequencies_hz[np.array(basis.kinds) == "bending"]
    np.testing.assert_allclose(bending[0::2], bending[1::2], rtol=1e-8)
    # Just above the 2nd torsional mode (23.58 Hz) and below the next bending pair (23.95 Hz).
    above = reduced_basis(paper_model, ReducedBasisSettings(cutoff_hz=23.7, **only))
    assert above.size == 51 and above.kinds.count("torsional") == 2


def test_modes_are_reproducible_and_pairs_ordered_xy_first(paper_model):
    # Regression: with ARPACK's random start and ties found by rounding ω², the order of
    # the y/z pairs, and the plane of the 49th mode (half of the 22.09 Hz pair), changed
    # from run to run.
    first = natural_modes(paper_model, 49)
    for _ in range(3):
        again = natural_modes(paper_model, 49)
        np.testing.assert_array_equal(again[0], first[0])
        np.testing.assert_array_equal(again[1], first[1])
    shapes = first[1]
    moves_v = np.abs(shapes[1::6]).max(axis=0) > 0
    moves_w = np.abs(shapes[2::6]).max(axis=0) > 0
    planes = "".join("y" if v else "z" if w else "-" for v, w in zip(moves_v, moves_w))
    assert planes == "yz" * 14 + "-" + "yz" * 4 + "-" + "yz" * 5 + "y"

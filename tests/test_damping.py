"""Damping and the torsional modes (docs/model.md, "Damping and the torsional modes").

The velocity-weakening bit torque is a negative damper at the bit; every torsional mode of
the fixed-free string has the same value φ(L)² = 2/(ρJL) there, so under the paper's
mass-proportional damping alone every torsional vector of a basis grows at the same rate
and the limit cycle depends on where the basis stops (issue 18). A stiffness-proportional
part β[K] damps the higher ones. That the default study's torsional dynamics are then
basis-converged is checked by the pipeline's verification rules (`make test-defaults`:
tests/test_pipeline.py::test_default_config_verification_as_documented).
"""

import numpy as np
import pytest

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.dynamics.simulate import reduced_system
from drillsim.dynamics.stability import torsional_stability
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, RPM

V0, OMEGA = 25.0 * M_PER_H, 57.5 * RPM  # the default study's convergence cell


@pytest.fixture(scope="module")
def models():
    """The paper's damping and the default one, each with every torsional mode < 320 Hz."""
    return {
        beta: build_model(
            ModelParameters.from_dict(
                {
                    "damping_stiffness": beta,
                    "reduced_basis": {"n_modes": 98, "axial_torsional_cutoff_hz": 320.0},
                }
            )
        )
        for beta in (0.0, 5.0e-4)
    }


def test_every_torsional_mode_has_the_same_bit_amplitude(models):
    model = models[0.0]
    p = model.parameters
    rho_j = p.density * p.polar_moment
    bit = 6 * (p.n_nodes - 1) + 3
    torsional = [j for j, kind in enumerate(model.basis.kinds) if kind == "torsional"]
    assert len(torsional) == 20  # 7.86 (2n - 1) Hz below 320 Hz
    amplitude = model.basis.vectors[bit, torsional] ** 2
    # Exact for the continuous bar; the 300 Hz modes (wavelength 40 h) are 0.25 % off.
    np.testing.assert_allclose(amplitude, 2.0 / (rho_j * p.length), rtol=3e-3)


def test_mass_proportional_damping_lets_every_torsional_mode_grow_alike(models):
    stability = torsional_stability(models[0.0], V0, OMEGA)
    assert stability.bit_damping < 0.0  # the falling branch of ξ
    modes = stability.frequency_hz < 310.0
    rates = stability.growth_rate[modes]
    assert rates.size >= 20
    # Equal growth rates −(c + d φ_L²)/2 from 7.86 Hz to 306 Hz.
    np.testing.assert_allclose(rates, rates[0], rtol=3e-3)
    p = models[0.0].parameters
    phi2 = 2.0 / (p.density * p.polar_moment * p.length)
    np.testing.assert_allclose(rates[0], -(p.damping + stability.bit_damping * phi2) / 2, rtol=2e-3)


def test_stiffness_damping_leaves_only_the_first_torsional_mode_unstable(models):
    stability = torsional_stability(models[5.0e-4], V0, OMEGA)
    assert stability.growth_rate[0] > 0.0  # stick-slip of the first mode remains
    assert np.all(stability.growth_rate[1:] < 0.0)
    # The criterion of docs/model.md: β ω₂² above the largest negative modal damping of
    # the bit at Γ_BR (|ξ'| ≤ 0.1776 on the falling branch).
    p = models[5.0e-4].parameters
    phi2 = 2.0 / (p.density * p.polar_moment * p.length)
    d_max = p.bit_rock.mu * p.bit_rock.gamma * p.borehole_radius * 0.1776
    omega2 = 2 * np.pi * stability.frequency_hz[1]
    assert p.damping_stiffness * omega2**2 > d_max * phi2


def test_reduced_damping_is_the_projection_of_the_assembled_one(models):
    model = models[5.0e-4]
    phi = model.basis.vectors
    system = reduced_system(model, V0, OMEGA, SimulationSettings())
    projected = phi.T @ (model.fe.damping @ phi)
    scale = np.abs(system.modal_damping).max()
    np.testing.assert_allclose(projected, np.diag(system.modal_damping), atol=1e-9 * scale)
    # A rigid motion is damped by c[M] alone (β[K] annihilates it).
    rigid = model.fe.rigid_translation() + model.fe.rigid_spin()
    np.testing.assert_allclose(
        model.fe.damping @ rigid, model.parameters.damping * (model.fe.mass @ rigid), atol=1e-6
    )

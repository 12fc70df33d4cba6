"""drillsim.uq.collocation: Gauss rules on the exact bit-rock laws, tensor and Smolyak
designs, the polynomial chaos expansion (issue 30, the library part)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.stats

from drillsim.uq.collocation import (
    ChaosExpansion,
    beta_rule,
    gamma_rule,
    orthonormal_polynomials,
    smolyak_design,
    tensor_design,
)
from drillsim.uq.laws import ParameterLaw, beta_shape_parameters, gamma_shape_scale

#: The default config's laws (config/config.yaml: α_BR 400 s/m ± 0.5 %, Γ_BR 30 kN ± 1 %,
#: μ_BR 0.4 ± 0.5 %) and ten times their dispersions.
DISPERSIONS = {"default": (0.005, 0.01, 0.005), "wide": (0.05, 0.1, 0.05)}


def laws(kind):
    d_alpha, d_gamma, d_mu = DISPERSIONS[kind]
    alpha = gamma_shape_scale(ParameterLaw("alpha", 400.0, d_alpha))
    gamma = gamma_shape_scale(ParameterLaw("gamma", 30e3, d_gamma))
    mu = beta_shape_parameters(ParameterLaw("mu", 0.4, d_mu))
    rule_of = (
        lambda n: gamma_rule(*alpha, n),
        lambda n: gamma_rule(*gamma, n),
        lambda n: beta_rule(*mu, n),
    )
    frozen = (
        scipy.stats.gamma(alpha[0], scale=alpha[1]),
        scipy.stats.gamma(gamma[0], scale=gamma[1]),
        scipy.stats.beta(*mu),
    )
    return rule_of, frozen


@pytest.mark.parametrize("kind", list(DISPERSIONS))
def test_the_gauss_rules_reproduce_the_laws_moments(kind):
    """Mean, variance, skewness and excess kurtosis of each law to 1e-10 with 3 nodes
    (exact to degree 5), at the paper's shape parameters (k = 4e4, a ≈ 2.4e4)."""
    rule_of, frozen = laws(kind)
    for make, law in zip(rule_of, frozen):
        rule = make(3)
        mean, var, skew, kurt = (float(v) for v in law.stats(moments="mvsk"))
        x, w = rule.nodes, rule.weights
        assert w.sum() == pytest.approx(1.0, abs=1e-14) and np.all(w > 0)
        m = w @ x
        v = w @ (x - m) ** 2
        assert m == pytest.approx(mean, rel=1e-12)
        assert v == pytest.approx(var, rel=1e-10)
        assert w @ (x - m) ** 3 / v**1.5 == pytest.approx(skew, rel=1e-8, abs=1e-10)
        assert w @ (x - m) ** 4 / v**2 - 3.0 == pytest.approx(kurt, rel=1e-6, abs=1e-10)


def test_the_orthonormal_polynomials_are_orthonormal_under_their_rule():
    rule_of, _ = laws("wide")
    for make in rule_of:
        rule = make(6)
        psi = orthonormal_polynomials(rule, rule.nodes, 5)
        gram = (psi * rule.weights) @ psi.T
        np.testing.assert_allclose(gram, np.eye(6), atol=1e-10)


def test_smolyak_level_1_has_7_nodes_and_integrates_degree_3():
    rule_of, frozen = laws("wide")
    nodes, weights = smolyak_design(rule_of, 1)
    assert nodes.shape == (7, 3)
    assert weights.sum() == pytest.approx(1.0, abs=1e-12)
    tensor_nodes, tensor_weights = tensor_design([make(2) for make in rule_of])
    means = np.array([law.mean() for law in frozen])
    stds = np.array([law.std() for law in frozen])
    for design in ((nodes, weights), (tensor_nodes, tensor_weights)):
        z = (design[0] - means) / stds
        w = design[1]
        assert w @ z[:, 0] ** 2 == pytest.approx(1.0, rel=1e-10)  # degree 2
        assert w @ (z[:, 0] * z[:, 1]) == pytest.approx(0.0, abs=1e-10)
        skew = float(frozen[2].stats(moments="s"))
        assert w @ z[:, 2] ** 3 == pytest.approx(skew, rel=1e-8)  # degree 3
    with pytest.raises(ValueError, match="^level: "):
        smolyak_design(rule_of, -1)


def test_a_linear_response_has_its_exact_moments_and_sobol_indices():
    """f = Σ cᵢ zᵢ in the standardised parameters: mean 0, variance Σ cᵢ², first-order and
    total Sobol' indices cᵢ²/Σ cⱼ², from the 7 Smolyak nodes."""
    rule_of, frozen = laws("default")
    nodes, weights = smolyak_design(rule_of, 1)
    means = np.array([law.mean() for law in frozen])
    stds = np.array([law.std() for law in frozen])
    c = np.array([0.5, 2.0, 1.0])
    values = ((nodes - means) / stds) @ c + 3.0
    chaos = ChaosExpansion.project([make(4) for make in rule_of], nodes, weights, values, 1)
    assert chaos.mean == pytest.approx(3.0, rel=1e-12)
    assert chaos.variance == pytest.approx(np.sum(c**2), rel=1e-10)
    np.testing.assert_allclose(chaos.sobol_first(), c**2 / np.sum(c**2), rtol=1e-9)
    np.testing.assert_allclose(chaos.sobol_total(), c**2 / np.sum(c**2), rtol=1e-9)
    probe = np.array([[401.0, 30.2e3, 0.401]])
    np.testing.assert_allclose(chaos(probe), ((probe - means) / stds) @ c + 3.0, rtol=1e-10)


def test_an_interaction_is_seen_in_the_total_indices_only():
    """f = z₁ + z₁ z₂ (degree 2, exact on the 3 × 3 tensor grid): Var = 1 + 1, S₁ = ½,
    S₂ = 0, the totals ST₁ = 1, ST₂ = ½."""
    rule_of, frozen = laws("wide")
    rules = [make(3) for make in rule_of]
    nodes, weights = tensor_design(rules)
    z = np.column_stack([r.standardised(nodes[:, k]) for k, r in enumerate(rules)])
    chaos = ChaosExpansion.project([make(4) for make in rule_of], nodes, weights,
                                   z[:, 0] + z[:, 0] * z[:, 1], 2)  # fmt: skip
    assert chaos.mean == pytest.approx(0.0, abs=1e-10)
    assert chaos.variance == pytest.approx(2.0, rel=1e-10)
    np.testing.assert_allclose(chaos.sobol_first(), [0.5, 0.0, 0.0], atol=1e-10)
    np.testing.assert_allclose(chaos.sobol_total(), [1.0, 0.5, 0.0], atol=1e-10)


def test_bad_rules_are_clear_errors():
    with pytest.raises(ValueError, match="^n: "):
        gamma_rule(4.0, 1.0, 0)
    with pytest.raises(ValueError, match="^a: "):
        beta_rule(0.0, 2.0, 3)

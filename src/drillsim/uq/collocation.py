"""Stochastic collocation on the exact bit-rock laws: Gauss rules, tensor and Smolyak
designs, and the polynomial chaos expansion they project onto (issue 30, the library part;
the pipeline does not use it yet).

The Gauss rules come from the three-term recurrences of the laws' own orthogonal
polynomials (Golub & Welsch 1969): generalised Laguerre for the Gamma laws of α_BR and Γ_BR
(paper eq. 18), Jacobi for the Beta law of μ_BR (eq. 22). The Jacobi matrix is formed in
the standardised variable z = (x − mean)/std, where it stays well conditioned at the
paper's shape parameters (k = 1/δ² = 4e4, a ≈ 2.4e4): chaospy's Beta moments are NaN
there, and a rule built in x loses its digits to the spread's smallness.

A :class:`Rule` integrates polynomials of degree ≤ 2n − 1 exactly in its law; the Smolyak
combination of such rules integrates total degree ≤ 2l + 1 at level l with far fewer nodes
than the tensor grid (7 nodes at level 1 in three dimensions against 8). The expansion in
the laws' orthonormal polynomials (:class:`ChaosExpansion`, pseudo-spectral projection)
gives the mean, the variance and the Sobol' indices from its coefficients and can be
sampled as a surrogate.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.stats

__all__ = [
    "ChaosExpansion",
    "Rule",
    "beta_rule",
    "gamma_rule",
    "smolyak_design",
    "tensor_design",
]


@dataclass(frozen=True)
class Rule:
    """A one-dimensional Gauss rule in a law: nodes x (the parameter's unit), weights
    (summing to 1), and the law's recurrence in the standardised variable z, which the
    orthonormal polynomials of :func:`orthonormal_polynomials` use."""

    nodes: np.ndarray
    weights: np.ndarray
    mean: float
    std: float
    diagonal: np.ndarray  # recurrence α_j of the monic polynomials in z, j = 0 … n − 1
    off_diagonal: np.ndarray  # √β_j, j = 1 … n − 1

    def standardised(self, x) -> np.ndarray:
        return (np.asarray(x, dtype=float) - self.mean) / self.std


def _golub_welsch(diagonal, off_diagonal, mean, std) -> Rule:
    z, vectors = scipy.linalg.eigh_tridiagonal(diagonal, off_diagonal)
    weights = vectors[0] ** 2
    return Rule(
        nodes=mean + std * z,
        weights=weights / weights.sum(),
        mean=mean,
        std=std,
        diagonal=np.asarray(diagonal, dtype=float),
        off_diagonal=np.asarray(off_diagonal, dtype=float),
    )


def gamma_rule(shape: float, scale: float, n: int) -> Rule:
    """n-point Gauss rule of Gamma(k = shape, θ = scale) (the Laguerre recurrence of
    y = x/θ, weight y^(k−1) e^(−y): α_j = 2j + k, β_j = j (j + k − 1), standardised by the
    mean k and the std √k of y).

    Parameters
    ----------
    shape, scale : float
        k (dimensionless, > 0) and θ (the parameter's unit, > 0):
        :func:`drillsim.uq.laws.gamma_shape_scale`.
    n : int
        Number of nodes (≥ 1).
    """
    _check(n, shape=shape, scale=scale)
    j = np.arange(n, dtype=float)
    root = math.sqrt(shape)
    diagonal = 2.0 * j / root  # (α_j − k)/√k
    off = np.sqrt(j[1:] * (j[1:] + shape - 1.0)) / root
    return _golub_welsch(diagonal, off, shape * scale, root * scale)


def beta_rule(a: float, b: float, n: int) -> Rule:
    """n-point Gauss rule of Beta(a, b) on [0, 1] (the Jacobi recurrence of t = 2x − 1,
    weight (1 − t)^(b−1) (1 + t)^(a−1), standardised by t's mean and std).

    Parameters
    ----------
    a, b : float
        Shape parameters (> 0): :func:`drillsim.uq.laws.beta_shape_parameters`.
    n : int
        Number of nodes (≥ 1).
    """
    _check(n, a=a, b=b)
    alpha, beta = b - 1.0, a - 1.0
    s = alpha + beta
    j = np.arange(n, dtype=float)
    mean_t = (a - b) / (a + b)
    std_t = 2.0 * math.sqrt(a * b / ((a + b) ** 2 * (a + b + 1.0)))
    # α_j − mean_t without the cancellation of two nearly equal numbers:
    # α_j = (β² − α²)/((2j + s)(2j + s + 2)), mean_t = (β − α)/(s + 2).
    two_j = 2.0 * j
    with np.errstate(invalid="ignore", divide="ignore"):
        diagonal = (beta - alpha) * (s / ((two_j + s) * (two_j + s + 2.0)) - 1.0 / (s + 2.0))
    diagonal[0] = 0.0  # α_0 is the mean
    diagonal = diagonal / std_t
    k = j[1:]
    t = 2.0 * k + s
    off = np.sqrt(4.0 * k * (k + alpha) * (k + beta) * (k + s) / (t**2 * (t + 1.0) * (t - 1.0)))
    rule_t = _golub_welsch(diagonal, off / std_t, mean_t, std_t)
    return Rule(
        nodes=0.5 * (rule_t.nodes + 1.0),
        weights=rule_t.weights,
        mean=0.5 * (mean_t + 1.0),
        std=0.5 * std_t,
        diagonal=rule_t.diagonal,
        off_diagonal=rule_t.off_diagonal,
    )


def _check(n, **positive):
    if int(n) != n or n < 1:
        raise ValueError(f"n: must be an integer >= 1, got {n}")
    for key, value in positive.items():
        if not value > 0.0:
            raise ValueError(f"{key}: must be > 0, got {value}")


def orthonormal_polynomials(rule: Rule, x, degree: int) -> np.ndarray:
    """The law's orthonormal polynomials ψ_0 … ψ_degree at x (shape (degree + 1, *x.shape)),
    from the three-term recurrence in z (``degree`` < the rule's node count)."""
    if degree > rule.off_diagonal.size:
        raise ValueError(f"degree: at most {rule.off_diagonal.size} with this rule, got {degree}")
    z = rule.standardised(x)
    psi = np.empty((degree + 1, *z.shape))
    psi[0] = 1.0
    if degree >= 1:
        psi[1] = (z - rule.diagonal[0]) / rule.off_diagonal[0]
    for d in range(1, degree):
        psi[d + 1] = (
            (z - rule.diagonal[d]) * psi[d] - rule.off_diagonal[d - 1] * psi[d - 1]
        ) / rule.off_diagonal[d]
    return psi


def tensor_design(rules: Sequence[Rule]) -> tuple[np.ndarray, np.ndarray]:
    """The tensor grid of the rules: nodes (N, d), weights (N,), N = Π nᵢ."""
    nodes = np.array(list(itertools.product(*(r.nodes for r in rules))))
    weights = np.prod(np.array(list(itertools.product(*(r.weights for r in rules)))), axis=1)
    return nodes, weights


def smolyak_design(
    rule_of: Sequence[Callable[[int], Rule]], level: int
) -> tuple[np.ndarray, np.ndarray]:
    """Smolyak's combination of Gauss rules with i nodes at index i (level l in d
    dimensions: Σ over l + 1 ≤ |i| ≤ l + d of (−1)^(l+d−|i|) C(d − 1, l + d − |i|) ⊗ U^(i));
    shared nodes (the one-point rules' means) merged. Exact for total degree ≤ 2l + 1;
    level 1 in three dimensions: the mean and two nodes along each axis, 7 in all.

    Parameters
    ----------
    rule_of : sequence of callables
        Per dimension, n ↦ the n-point rule of its law.
    level : int
        l ≥ 0 (level 0: the mean point).
    """
    d = len(rule_of)
    if int(level) != level or level < 0:
        raise ValueError(f"level: must be an integer >= 0, got {level}")
    cache: dict[tuple[int, int], Rule] = {}
    merged: dict[tuple[float, ...], float] = {}
    exact: dict[tuple[float, ...], np.ndarray] = {}
    q = level + d
    for index in itertools.product(range(1, level + 2), repeat=d):
        total = sum(index)
        if not q - d + 1 <= total <= q:
            continue
        coefficient = (-1) ** (q - total) * math.comb(d - 1, q - total)
        rules = []
        for dim, i in enumerate(index):
            key = (dim, i)
            if key not in cache:
                cache[key] = rule_of[dim](i)
            rules.append(cache[key])
        nodes, weights = tensor_design(rules)
        for node, weight in zip(nodes, weights):
            key = tuple(node.tolist())  # the same rule gives the same node, bit for bit
            exact.setdefault(key, node)
            merged[key] = merged.get(key, 0.0) + coefficient * weight
    keep = [key for key, weight in merged.items() if weight != 0.0]
    nodes = np.array([exact[key] for key in keep])
    weights = np.array([merged[key] for key in keep])
    return nodes, weights


@dataclass(frozen=True)
class ChaosExpansion:
    """f ≈ Σ_α c_α Ψ_α(x) over total degree ≤ ``degree`` in the laws' orthonormal
    polynomials, the coefficients projected by a quadrature (pseudo-spectral)."""

    rules: tuple[Rule, ...]
    multi_indices: np.ndarray  # (P, d)
    coefficients: np.ndarray  # (P,)

    @classmethod
    def project(cls, rules, nodes, weights, values, degree: int) -> ChaosExpansion:
        """c_α = Σ_k w_k f(x_k) Ψ_α(x_k) for |α| ≤ degree."""
        rules = tuple(rules)
        d = len(rules)
        multi = np.array(
            [a for a in itertools.product(range(degree + 1), repeat=d) if sum(a) <= degree]
        )
        psi = [orthonormal_polynomials(r, nodes[:, k], degree) for k, r in enumerate(rules)]
        basis = np.prod([psi[k][multi[:, k]] for k in range(d)], axis=0)  # (P, N)
        coefficients = basis @ (np.asarray(weights) * np.asarray(values, dtype=float))
        return cls(rules, multi, coefficients)

    @property
    def mean(self) -> float:
        return float(self.coefficients[0])

    @property
    def variance(self) -> float:
        return float(np.sum(self.coefficients[1:] ** 2))

    def sobol_first(self) -> np.ndarray:
        """First-order Sobol' indices: the variance of the terms in one variable alone."""
        c2 = self.coefficients**2
        only = [
            (self.multi_indices[:, k] > 0)
            & (self.multi_indices.sum(axis=1) == self.multi_indices[:, k])
            for k in range(len(self.rules))
        ]
        return np.array([c2[mask].sum() for mask in only]) / self.variance

    def sobol_total(self) -> np.ndarray:
        """Total Sobol' indices: the variance of every term in that variable."""
        c2 = self.coefficients**2
        return (
            np.array([c2[self.multi_indices[:, k] > 0].sum() for k in range(len(self.rules))])
            / self.variance
        )

    def __call__(self, x) -> np.ndarray:
        """The surrogate at points x, shape (N, d)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        degree = int(self.multi_indices.max())
        psi = [orthonormal_polynomials(r, x[:, k], degree) for k, r in enumerate(self.rules)]
        basis = np.prod([psi[k][self.multi_indices[:, k]] for k in range(len(self.rules))], axis=0)
        return self.coefficients @ basis

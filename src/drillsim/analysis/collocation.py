"""Stochastic collocation on the exact bit-rock laws: Gauss rules, tensor and Smolyak
designs, and the polynomial chaos expansion projected on them (issue 30, the library part;
the pipeline does not use it yet).

The Gauss rule of each law comes from the three-term recurrence of its orthonormal
polynomials (Golub & Welsch 1969), the one :mod:`drillsim.analysis.pce` builds from
chaospy's ``ttr`` in the standardised variable z = (x − m)/σ, where it keeps its digits at
the paper's shape parameters (k = 4e4, a ≈ 2.4e4). A rule of n nodes integrates polynomials
of degree ≤ 2n − 1 exactly; Smolyak's combination of such rules integrates total degree
≤ 2l + 1 at level l with fewer nodes than the tensor grid (7 at level 1 in three
dimensions against 8). :func:`project` gives the expansion's coefficients by quadrature
(pseudo-spectral projection) as a :class:`~drillsim.analysis.pce.PolynomialChaos`: mean,
variance (Σ c², never negative, unlike Σ w (f − mean)² with Smolyak's negative weights),
Sobol' indices and the surrogate.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import scipy.linalg

from drillsim.analysis.pce import (
    PolynomialChaos,
    _Recurrence,
    design_matrix,
    marginals,
    multi_indices,
)

__all__ = ["gauss_rule", "project", "smolyak_design", "tensor_design"]


def gauss_rule(marginal, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The n-point Gauss rule of one law: nodes (its unit) and weights (summing to 1).

    Parameters
    ----------
    marginal : chaospy.Distribution
        A univariate law (e.g. a marginal of :func:`drillsim.uq.laws.joint_distribution`).
    n : int
        Number of nodes (≥ 1).
    """
    if int(n) != n or n < 1:
        raise ValueError(f"n: must be an integer >= 1, got {n}")
    recurrence = _Recurrence.of(marginal, max(n - 1, 1))
    z, vectors = scipy.linalg.eigh_tridiagonal(recurrence.a[:n], recurrence.sqrt_b[1:n])
    weights = vectors[0] ** 2
    return recurrence.mean + recurrence.std * z, weights / weights.sum()


def tensor_design(distribution, counts) -> tuple[np.ndarray, np.ndarray]:
    """The tensor grid of each marginal's Gauss rule of ``counts[j]`` nodes: nodes (N, d),
    weights (N,), N = Π counts."""
    rules = [gauss_rule(m, n) for m, n in zip(marginals(distribution), counts, strict=True)]
    return _tensor(rules)


def _tensor(rules):
    nodes = np.array(list(itertools.product(*(x for x, _ in rules))))
    weights = np.prod(np.array(list(itertools.product(*(w for _, w in rules)))), axis=1)
    return nodes, weights


def smolyak_design(distribution, level: int) -> tuple[np.ndarray, np.ndarray]:
    """Smolyak's combination of Gauss rules with i nodes at index i: at level l in d
    dimensions Σ over l + 1 ≤ |i| ≤ l + d of (−1)^(l+d−|i|) C(d − 1, l + d − |i|) ⊗ U^(i),
    shared nodes (the one-point rules' means) merged and cancelled ones dropped. Exact for
    total degree ≤ 2l + 1; level 1 in three dimensions: the mean and two nodes along each
    axis, 7 in all."""
    if int(level) != level or level < 0:
        raise ValueError(f"level: must be an integer >= 0, got {level}")
    laws = marginals(distribution)
    d = len(laws)
    rules = {(j, i): gauss_rule(laws[j], i) for j in range(d) for i in range(1, level + 2)}
    merged: dict[tuple[float, ...], float] = {}
    q = level + d
    for index in itertools.product(range(1, level + 2), repeat=d):
        total = sum(index)
        if not q - d + 1 <= total <= q:
            continue
        coefficient = (-1) ** (q - total) * math.comb(d - 1, q - total)
        nodes, weights = _tensor([rules[(j, i)] for j, i in enumerate(index)])
        for node, weight in zip(nodes, weights):
            key = tuple(node.tolist())  # the same rule gives the same node, bit for bit
            merged[key] = merged.get(key, 0.0) + coefficient * weight
    kept = [key for key, weight in merged.items() if weight != 0.0]
    return np.array(kept), np.array([merged[key] for key in kept])


def project(nodes, weights, values, distribution, degree: int) -> PolynomialChaos:
    """The expansion of total degree ``degree`` with c_a = Σ_k w_k f(x_k) Ψ_a(x_k).

    Exact when the design integrates f Ψ_a exactly (f a polynomial of degree ≤ 2l + 1 −
    ``degree`` on a Smolyak design of level l). ``loo_error`` is NaN: a projection has no
    leave-one-out error; the level-to-level difference is its error estimate.
    """
    nodes = np.atleast_2d(np.asarray(nodes, dtype=float))
    laws = marginals(distribution)
    recurrences = tuple(_Recurrence.of(law, degree) for law in laws)
    indices = multi_indices(len(laws), degree)
    matrix = design_matrix(nodes, recurrences, indices)
    coefficients = matrix.T @ (np.asarray(weights) * np.asarray(values, dtype=float))
    return PolynomialChaos(
        degree=degree,
        indices=indices,
        coefficients=coefficients,
        loo_error=math.nan,
        n_samples=nodes.shape[0],
        recurrences=recurrences,
    )

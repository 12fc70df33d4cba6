"""The polynomial chaos expansion projected on a collocation design (issue 30).

The designs — Gauss rules on the exact laws, tensor and Smolyak designs, the nested designs
of a study — are in :mod:`drillsim.uq.quadrature` (a collocation study's realisations are
their nodes) and re-exported here. :func:`project` gives the expansion's coefficients by
quadrature (pseudo-spectral projection) as a
:class:`~drillsim.analysis.pce.PolynomialChaos`: mean, variance (Σ c², never negative,
unlike Σ w (f − mean)² with Smolyak's negative weights), Sobol' indices and the surrogate.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim.analysis.pce import PolynomialChaos, design_matrix, multi_indices
from drillsim.uq.quadrature import (
    Recurrence,
    gauss_rule,
    level_weights,
    marginals,
    nested_nodes,
    smolyak_design,
    tensor_design,
)

__all__ = [
    "gauss_rule",
    "level_weights",
    "nested_nodes",
    "project",
    "smolyak_design",
    "tensor_design",
]


def project(nodes, weights, values, distribution, degree: int) -> PolynomialChaos:
    """The expansion of total degree ``degree`` with c_a = Σ_k w_k f(x_k) Ψ_a(x_k).

    Exact when the design integrates f Ψ_a exactly (f a polynomial of degree ≤ 2l + 1 −
    ``degree`` on a Smolyak design of level l). ``loo_error`` is NaN: a projection has no
    leave-one-out error; the level-to-level difference is its error estimate.
    """
    nodes = np.atleast_2d(np.asarray(nodes, dtype=float))
    laws = marginals(distribution)
    recurrences = tuple(Recurrence.of(law, degree) for law in laws)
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

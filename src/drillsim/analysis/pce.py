"""Polynomial chaos expansions (PCE) fitted by least squares on samples of the inputs.

The machinery behind the Sobol' indices of :mod:`drillsim.analysis.sensitivity`: an
expansion y ≈ Σ_a c_a Ψ_a(x) of an output in polynomials orthonormal for the joint law of
independent inputs, fitted on samples already drawn (no new simulations):

1. **Basis.** For each independent input law (a chaospy distribution) the orthonormal
   polynomials of that law are built from chaospy's three-term recurrence coefficients
   (``dist.ttr``) and evaluated in the standardised variable z = (x − m)/σ, which keeps
   them well conditioned even for the paper's 0.5 % dispersions (where the raw
   polynomial coefficients reach 1e12). The multivariate basis is the set of products
   Ψ_a(x) = Π_j p_{a_j}(x_j) with total degree |a| ≤ p, orthonormal for the joint law.
2. **Regression.** The coefficients c_a of y ≈ Σ_a c_a Ψ_a(x) are the least-squares
   solution on the realisations (n samples, P terms; P < n is required).
3. **Degree.** p is chosen among 1 … ``max_degree`` (only degrees with P < n) by the
   relative leave-one-out error, which for least squares has the closed form

       ε_LOO = Σ_i ((y_i − ŷ_i) / (1 − h_i))² / Σ_i (y_i − ȳ)²,

   h_i the diagonal of the hat matrix Ψ (ΨᵀΨ)⁻¹ Ψᵀ (from a QR factorisation).

With too few samples for even a degree-1 expansion (P = d + 1 terms need n ≥ d + 2
samples), with an output that does not vary, or with a rank-deficient design,
:class:`NotFittable` says why.

The coefficients are in the unit of the output; errors are dimensionless.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from drillsim.uq.quadrature import Recurrence as _Recurrence
from drillsim.uq.quadrature import marginals


class NotFittable(ValueError):
    """No expansion can be fitted to the samples (too few, no spread, rank deficient)."""


# ------------------------------------------------------------------------ the basis


def multi_indices(dimension: int, degree: int) -> np.ndarray:
    """Every multi-index a ∈ ℕ^d with |a| ≤ degree, by total degree then lexicographic.

    Returns
    -------
    numpy.ndarray of int
        Shape (P, d) with P = C(degree + d, d); row 0 is the constant term.
    """
    rows = [
        a
        for total in range(degree + 1)
        for a in sorted(itertools.product(range(total + 1), repeat=dimension), reverse=True)
        if sum(a) == total
    ]
    return np.array(rows, dtype=int).reshape(-1, dimension)


def n_terms(dimension: int, degree: int) -> int:
    """Number of terms P = C(degree + d, d) of a total-degree expansion."""
    return math.comb(degree + dimension, dimension)


def design_matrix(
    samples: np.ndarray, recurrences: Sequence[_Recurrence], indices: np.ndarray
) -> np.ndarray:
    """Ψ[i, a] = Π_j p_{a_j}(x_ij): shape (n, P)."""
    degree = int(indices.max()) if indices.size else 0
    univariate = [rec.evaluate(samples[:, j], degree) for j, rec in enumerate(recurrences)]
    matrix = np.ones((samples.shape[0], indices.shape[0]))
    for j, values in enumerate(univariate):
        matrix *= values[indices[:, j]].T
    return matrix


# ------------------------------------------------------------------------ the fit


@dataclass(frozen=True)
class PolynomialChaos:
    """A least-squares polynomial chaos expansion and what it tells.

    Attributes
    ----------
    degree : int
        Total degree p.
    indices : numpy.ndarray
        Multi-indices (P, d) of the terms.
    coefficients : numpy.ndarray
        c_a, in the unit of the output (orthonormal basis).
    loo_error : float
        Relative leave-one-out error ε_LOO (dimensionless).
    n_samples : int
        Samples of the fit.
    """

    degree: int
    indices: np.ndarray
    coefficients: np.ndarray
    loo_error: float
    n_samples: int
    recurrences: tuple = field(repr=False, default=())

    @property
    def n_terms(self) -> int:
        return int(self.indices.shape[0])

    @property
    def mean(self) -> float:
        """E[y] of the expansion (the constant coefficient)."""
        return float(self.coefficients[0])

    @property
    def variance(self) -> float:
        """Var[y] of the expansion, Σ_{a≠0} c_a²."""
        return float(np.sum(self.coefficients[1:] ** 2))

    @property
    def first_order(self) -> np.ndarray:
        """First-order Sobol' indices S_j (shape (d,))."""
        squares = self.coefficients**2
        only = (self.indices > 0) & ((self.indices > 0).sum(axis=1) == 1)[:, None]
        return (only * squares[:, None]).sum(axis=0) / self.variance

    @property
    def total_order(self) -> np.ndarray:
        """Total Sobol' indices ST_j (shape (d,))."""
        squares = self.coefficients**2
        return ((self.indices > 0) * squares[:, None]).sum(axis=0) / self.variance

    def __call__(self, samples) -> np.ndarray:
        """The expansion at ``samples`` (shape (n, d)), in the unit of the output."""
        samples = np.atleast_2d(np.asarray(samples, dtype=float))
        return design_matrix(samples, self.recurrences, self.indices) @ self.coefficients


def _least_squares(matrix: np.ndarray, values: np.ndarray):
    """Coefficients, hat-matrix diagonal and rank of the least-squares fit (QR)."""
    q, r = np.linalg.qr(matrix, mode="reduced")
    diagonal = np.abs(np.diag(r))
    rank = int(np.sum(diagonal > 1e-10 * max(diagonal.max(initial=0.0), 1e-300)))
    if rank < matrix.shape[1]:
        return None, None, rank
    coefficients = np.linalg.solve(r, q.T @ values)
    leverage = np.sum(q**2, axis=1)
    return coefficients, leverage, rank


def fit_pce(samples, values, distribution, degree: int) -> PolynomialChaos:
    """Least-squares PCE of total degree ``degree`` with its leave-one-out error.

    Parameters
    ----------
    samples : array_like
        Inputs, shape (n, d), column j drawn from marginal j of ``distribution``.
    values : array_like
        Outputs, shape (n,), finite.
    distribution : chaospy.Distribution
        Joint law of independent inputs (``chaospy.J(...)``) or a univariate law (d = 1).
    degree : int
        Total degree p ≥ 1; needs P = C(p + d, d) < n.

    Returns
    -------
    PolynomialChaos

    Raises
    ------
    NotFittable
        Too few samples for the degree, a rank-deficient design, or leverage 1.
    """
    samples = np.asarray(samples, dtype=float)
    values = np.asarray(values, dtype=float).reshape(-1)
    if samples.ndim == 1:
        samples = samples[:, None]
    laws = marginals(distribution)
    n, d = samples.shape
    if d != len(laws):
        raise ValueError(f"samples: {d} columns for a distribution of {len(laws)} inputs")
    if values.size != n:
        raise ValueError(f"values: {values.size} values for {n} samples")
    if not (np.all(np.isfinite(samples)) and np.all(np.isfinite(values))):
        raise ValueError("samples, values: must be finite (drop failed realisations first)")
    terms = n_terms(d, degree)
    if terms >= n:
        raise NotFittable(
            f"{n} samples: a degree-{degree} expansion of {d} inputs has "
            f"{terms} terms and needs at least {terms + 1}"
        )
    recurrences = tuple(_Recurrence.of(law, degree) for law in laws)
    indices = multi_indices(d, degree)
    matrix = design_matrix(samples, recurrences, indices)
    coefficients, leverage, rank = _least_squares(matrix, values)
    if coefficients is None:
        raise NotFittable(
            f"degree {degree}: the design matrix has rank {rank} < {terms} "
            "terms (samples do not spread over every input)"
        )
    if np.any(leverage >= 1.0 - 1e-10):
        raise NotFittable(f"degree {degree}: a sample has leverage 1 (leave-one-out undefined)")
    residuals = values - matrix @ coefficients
    spread = np.sum((values - values.mean()) ** 2)
    loo = float(np.sum((residuals / (1.0 - leverage)) ** 2) / spread)
    return PolynomialChaos(
        degree=degree,
        indices=indices,
        coefficients=coefficients,
        loo_error=loo,
        n_samples=n,
        recurrences=recurrences,
    )


def select_pce(samples, values, distribution, max_degree: int = 4) -> PolynomialChaos:
    """The PCE of degree 1 … ``max_degree`` with the smallest leave-one-out error.

    Degrees with P ≥ n terms are not tried; on a tie (errors within 1e-12, e.g. two
    exact fits) the lower degree is kept.

    Raises
    ------
    NotFittable
        With the reason, when no degree can be fitted or the output has no spread.
    """
    values = np.asarray(values, dtype=float).reshape(-1)
    samples = np.asarray(samples, dtype=float)
    if samples.ndim == 1:
        samples = samples[:, None]
    if values.size < 2 or not np.std(values) > 1e-12 * max(abs(float(np.mean(values))), 1e-300):
        raise NotFittable(f"the output does not vary over the {values.size} samples")
    best, reasons = None, []
    for degree in range(1, max_degree + 1):
        try:
            candidate = fit_pce(samples, values, distribution, degree)
        except NotFittable as exc:
            reasons.append(str(exc))
            if n_terms(samples.shape[1], degree) >= values.size:
                break
            continue
        # A higher degree must lower the error by more than round-off to be preferred.
        if best is None or candidate.loo_error < best.loo_error - 1e-12:
            best = candidate
    if best is None:
        raise NotFittable(reasons[0] if reasons else "no degree to try")
    return best

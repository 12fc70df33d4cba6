"""Global sensitivity: Sobol' indices from a polynomial chaos expansion (PCE).

Which uncertain bit-rock parameter (α_BR, Γ_BR, μ_BR) drives the spread of the rate of
penetration, the efficiency and the maximum von Mises stress? The answer is computed per
grid cell from the Monte Carlo realisations the study has already simulated, without
new simulations:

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
4. **Indices.** With an orthonormal basis the variance is V = Σ_{a≠0} c_a², and

       S_j  = Σ_{a: a_j > 0, a_k = 0 (k ≠ j)} c_a² / V      (first order)
       ST_j = Σ_{a: a_j > 0} c_a² / V                         (total)

   so 0 ≤ S_j ≤ ST_j ≤ 1, Σ_j S_j ≤ 1 ≤ Σ_j ST_j, and 1 − Σ_j S_j is the share of the
   variance due to interactions (:func:`check_indices` verifies these).

The fit degrades gracefully: with too few successful samples for even a degree-1
expansion (P = d + 1 terms need n ≥ d + 2 samples), with an output that does not vary,
or with a rank-deficient design, the indices are NaN and the reason is returned. A fit
whose ε_LOO exceeds the tolerance is returned with the verdict ``poor fit``.

Everything is SI; indices and errors are dimensionless.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drillsim.config import config_section, schema_default
from drillsim.units import M_PER_H, RPM

#: Observables of the stochastic map whose indices are computed, and their SI units.
OBSERVABLES: dict[str, str] = {"rop": "m s-1", "efficiency": "1", "max_von_mises": "Pa"}

#: Long names of the observables (NetCDF, figures).
OBSERVABLE_NAMES: dict[str, str] = {
    "rop": "rate of penetration",
    "efficiency": "drilling efficiency",
    "max_von_mises": "maximum von Mises stress",
}

#: Per-realisation variables of the stochastic map holding each parameter's draw.
PARAMETER_VARIABLES: dict[str, str] = {"alpha": "alpha_br", "gamma": "gamma_br", "mu": "mu_br"}

#: Symbols of the parameters (figures, tables).
PARAMETER_SYMBOLS: dict[str, str] = {"alpha": "α_BR", "gamma": "Γ_BR", "mu": "μ_BR"}

#: ``fit_status`` codes of :class:`SensitivityResult`.
FIT_OK, FIT_POOR, FIT_NONE = 0, 1, 2
FIT_STATUS_MEANINGS = "ok poor_fit not_fitted"

#: Tolerance of :func:`check_indices` on the inequalities between indices.
INDEX_TOLERANCE = 1e-9


@dataclass(frozen=True)
class SensitivitySettings:
    """The ``sensitivity`` config section.

    Attributes
    ----------
    max_degree : int
        Highest total degree tried (the chosen one also needs fewer terms than samples).
    loo_tolerance : float
        A fit is ``ok`` when its relative leave-one-out error is at most this value,
        ``poor fit`` above it.
    """

    max_degree: int = schema_default("sensitivity.max_degree")
    loo_tolerance: float = schema_default("sensitivity.loo_tolerance")

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None) -> SensitivitySettings:
        """Build from the ``sensitivity`` section (schema-checked, defaults filled in).

        Raises
        ------
        ConfigError
            A ValueError naming the key.
        """
        section = config_section({"sensitivity": section}, "sensitivity")
        return cls(
            max_degree=int(section["max_degree"]), loo_tolerance=float(section["loo_tolerance"])
        )


class NotFittable(ValueError):
    """No expansion can be fitted to the samples (too few, no spread, rank deficient)."""


# ------------------------------------------------------------------------ the basis


def marginals(distribution) -> list:
    """The independent marginals of a chaospy distribution (univariate or ``chaospy.J``).

    Raises
    ------
    ValueError
        If the components are stochastically dependent.
    """
    if getattr(distribution, "stochastic_dependent", False):
        raise ValueError(
            "distribution: the inputs must be independent (a chaospy.J of univariate laws)"
        )
    if len(distribution) == 1:
        return [distribution]
    return [distribution[j] for j in range(len(distribution))]


@dataclass(frozen=True)
class _Recurrence:
    """Orthonormal polynomials of one law in the standardised variable z = (x − m)/σ."""

    mean: float
    std: float
    a: np.ndarray  # a'_k, k = 0 … p−1
    sqrt_b: np.ndarray  # √b'_k, k = 0 … p (entry 0 unused)

    @classmethod
    def of(cls, marginal, degree: int) -> _Recurrence:
        a, b = np.asarray(marginal.ttr(np.arange(degree + 1)), dtype=float).reshape(2, -1)
        mean, variance = float(a[0]), float(b[1]) if degree >= 1 else float("nan")
        if degree >= 1 and not (np.isfinite(variance) and variance > 0):
            raise ValueError(f"distribution: non-positive variance {variance} of {marginal}")
        std = math.sqrt(variance) if degree >= 1 else 1.0
        a_std = (a - mean) / std
        b_std = b / std**2
        if np.any(b_std[1:] <= 0) or not np.all(np.isfinite(b_std[1:])):
            raise ValueError(f"distribution: invalid recurrence coefficients of {marginal}")
        sqrt_b = np.sqrt(np.where(np.arange(b_std.size) >= 1, b_std, 1.0))
        return cls(mean=mean, std=std, a=a_std, sqrt_b=sqrt_b)

    def evaluate(self, x: np.ndarray, degree: int) -> np.ndarray:
        """p_0 … p_degree at ``x`` (raw variable): shape (degree + 1, n)."""
        z = (np.asarray(x, dtype=float) - self.mean) / self.std
        values = np.empty((degree + 1, z.size))
        values[0] = 1.0
        if degree >= 1:
            values[1] = (z - self.a[0]) / self.sqrt_b[1]
        for k in range(1, degree):
            values[k + 1] = (
                (z - self.a[k]) * values[k] - self.sqrt_b[k] * values[k - 1]
            ) / self.sqrt_b[k + 1]
        return values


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


# ------------------------------------------------------------------------ indices


@dataclass(frozen=True)
class SensitivityResult:
    """Sobol' indices of one output with the quality of the expansion behind them.

    Attributes
    ----------
    first_order, total_order : numpy.ndarray
        S_j and ST_j per input (NaN when not fitted).
    loo_error : float
        Relative leave-one-out error of the chosen expansion.
    degree, n_terms, n_samples : int
        Chosen total degree (−1 when not fitted), its number of terms, samples used.
    mean, std : float
        Mean and standard deviation of the output from the expansion (output unit).
    status : int
        :data:`FIT_OK`, :data:`FIT_POOR` or :data:`FIT_NONE`.
    reason : str
        The verdict in words (``ok: LOO error 0.2 % <= 5 %``, ``not fitted: ...``).
    """

    first_order: np.ndarray
    total_order: np.ndarray
    loo_error: float
    degree: int
    n_terms: int
    n_samples: int
    mean: float
    std: float
    status: int
    reason: str

    @property
    def dominant(self) -> int:
        """Index of the input with the largest total index (−1 when not fitted)."""
        if self.status == FIT_NONE or not np.all(np.isfinite(self.total_order)):
            return -1
        return int(np.argmax(self.total_order))


def check_indices(first_order, total_order, tolerance: float = INDEX_TOLERANCE) -> None:
    """Check 0 ≤ S_j ≤ ST_j ≤ 1, Σ S_j ≤ 1 and Σ ST_j ≥ 1 (within ``tolerance``).

    Raises
    ------
    ValueError
        Naming the violated relation.
    """
    first, total = np.asarray(first_order, float), np.asarray(total_order, float)
    if np.any(first < -tolerance) or np.any(total > 1 + tolerance):
        raise ValueError(f"Sobol' indices outside [0, 1]: S = {first}, ST = {total}")
    if np.any(first > total + tolerance):
        raise ValueError(f"first-order index above the total one: S = {first}, ST = {total}")
    if first.sum() > 1 + tolerance:
        raise ValueError(f"sum of first-order indices {first.sum():.6g} > 1")
    if total.sum() < 1 - tolerance:
        raise ValueError(f"sum of total indices {total.sum():.6g} < 1")


def sobol_indices(
    samples, values, distribution, max_degree: int = 4, loo_tolerance: float = 0.05
) -> SensitivityResult:
    """Sobol' indices of ``values`` with respect to the inputs, from a selected PCE.

    The code path of the study (:func:`sensitivity_map`) and of the tests on functions
    with known indices.

    Parameters
    ----------
    samples : array_like
        Inputs, shape (n, d), drawn from ``distribution``.
    values : array_like
        Outputs, shape (n,); non-finite values (failed runs) are dropped with their row.
    distribution : chaospy.Distribution
        Joint law of the independent inputs.
    max_degree : int
        Highest total degree tried.
    loo_tolerance : float
        Largest relative LOO error of an ``ok`` fit.

    Returns
    -------
    SensitivityResult
        NaN indices and the reason when no expansion can be fitted.
    """
    samples = np.asarray(samples, dtype=float)
    if samples.ndim == 1:
        samples = samples[:, None]
    values = np.asarray(values, dtype=float).reshape(-1)
    keep = np.isfinite(values) & np.all(np.isfinite(samples), axis=1)
    samples, values = samples[keep], values[keep]
    d = len(marginals(distribution))
    nan = np.full(d, np.nan)
    try:
        pce = select_pce(samples, values, distribution, max_degree)
    except NotFittable as exc:
        return SensitivityResult(
            nan,
            nan.copy(),
            math.nan,
            -1,
            0,
            int(values.size),
            float(np.mean(values)) if values.size else math.nan,
            float(np.std(values)) if values.size else math.nan,
            FIT_NONE,
            f"not fitted: {exc}",
        )
    first, total = pce.first_order, pce.total_order
    check_indices(first, total)
    ok = pce.loo_error <= loo_tolerance
    reason = (
        f"{'ok' if ok else 'poor fit'}: LOO error {100 * pce.loo_error:.2g} % "
        f"{'<=' if ok else '>'} {100 * loo_tolerance:g} % (degree {pce.degree}, "
        f"{pce.n_terms} terms, {pce.n_samples} samples)"
    )
    return SensitivityResult(
        first,
        total,
        pce.loo_error,
        pce.degree,
        pce.n_terms,
        pce.n_samples,
        pce.mean,
        math.sqrt(pce.variance),
        FIT_OK if ok else FIT_POOR,
        reason,
    )


# ------------------------------------------------------------------------ the study


def sensitivity_map(
    stochastic,
    laws,
    settings: SensitivitySettings | None = None,
    observables: Sequence[str] = tuple(OBSERVABLES),
):
    """Sobol' indices of the observables per grid cell of a stochastic map.

    Parameters
    ----------
    stochastic : xarray.Dataset
        ``results/maps/stochastic.nc``: per-realisation observables and the drawn
        ``alpha_br``, ``gamma_br``, ``mu_br`` on (V0, Omega, realization).
    laws : drillsim.uq.laws.BitRockLaws
        The laws the realisations were drawn from (basis of the expansion).
    settings : SensitivitySettings, optional
    observables : sequence of str
        Names among :data:`OBSERVABLES`.

    Returns
    -------
    xarray.Dataset
        Dims ``observable``, ``V0``, ``Omega``, ``parameter``: ``first_order``,
        ``total_order`` (1), ``sum_first_order``, ``loo_error``, ``degree``, ``n_terms``,
        ``n_samples``, ``dominant_parameter`` (index into ``parameter`` of the largest
        total index, −1 when not fitted), ``fit_status`` (0 ok, 1 poor fit, 2 not
        fitted), ``fit_reason``; and ``<observable>_pce_mean``, ``<observable>_pce_std``
        in the observable's unit. Failed realisations (nonzero status or NaN) are left
        out of each cell's fit.
    """
    import xarray as xr

    from drillsim.analysis.optima import failed_realisations
    from drillsim.uq.laws import PARAMETER_NAMES, joint_distribution

    settings = settings or SensitivitySettings()
    distribution = joint_distribution(laws)
    stochastic = stochastic.transpose("V0", "Omega", "realization")
    failed = failed_realisations(stochastic).values
    inputs = np.stack(
        [stochastic[PARAMETER_VARIABLES[name]].values for name in PARAMETER_NAMES], axis=-1
    )
    n_v0, n_omega = stochastic.sizes["V0"], stochastic.sizes["Omega"]
    d = len(PARAMETER_NAMES)
    shape = (len(observables), n_v0, n_omega)
    first = np.full(shape + (d,), np.nan)
    total = np.full(shape + (d,), np.nan)
    loo = np.full(shape, np.nan)
    degree = np.full(shape, -1, dtype=np.int16)
    terms = np.zeros(shape, dtype=np.int16)
    samples = np.zeros(shape, dtype=np.int32)
    dominant = np.full(shape, -1, dtype=np.int8)
    status = np.full(shape, FIT_NONE, dtype=np.int8)
    reason = np.full(shape, "", dtype=object)
    means = {name: np.full((n_v0, n_omega), np.nan) for name in observables}
    stds = {name: np.full((n_v0, n_omega), np.nan) for name in observables}
    for k, name in enumerate(observables):
        values = stochastic[name].values
        for i in range(n_v0):
            for j in range(n_omega):
                y = np.where(failed[i, j], np.nan, values[i, j])
                result = sobol_indices(
                    inputs[i, j], y, distribution, settings.max_degree, settings.loo_tolerance
                )
                first[k, i, j], total[k, i, j] = result.first_order, result.total_order
                loo[k, i, j], degree[k, i, j] = result.loo_error, result.degree
                terms[k, i, j], samples[k, i, j] = result.n_terms, result.n_samples
                dominant[k, i, j], status[k, i, j] = result.dominant, result.status
                reason[k, i, j] = result.reason
                if result.status != FIT_NONE:
                    means[name][i, j], stds[name][i, j] = result.mean, result.std

    dims = ("observable", "V0", "Omega")
    one = {"units": "1"}
    data = {
        "first_order": (
            dims + ("parameter",),
            first,
            {
                **one,
                "long_name": "first-order Sobol' index S_j (share of the variance due "
                "to parameter j alone)",
                "valid_range": [0.0, 1.0],
            },
        ),
        "total_order": (
            dims + ("parameter",),
            total,
            {
                **one,
                "long_name": "total Sobol' index ST_j (share of the variance involving "
                "parameter j)",
                "valid_range": [0.0, 1.0],
            },
        ),
        "sum_first_order": (
            dims,
            first.sum(axis=-1),
            {
                **one,
                "long_name": "sum of the first-order indices (1 minus the share of interactions)",
            },
        ),
        "loo_error": (
            dims,
            loo,
            {**one, "long_name": "relative leave-one-out error of the polynomial chaos expansion"},
        ),
        "degree": (
            dims,
            degree,
            {**one, "long_name": "total degree of the expansion (-1: not fitted)"},
        ),
        "n_terms": (dims, terms, {**one, "long_name": "number of terms of the expansion"}),
        "n_samples": (dims, samples, {**one, "long_name": "successful realisations fitted"}),
        "dominant_parameter": (
            dims,
            dominant,
            {
                **one,
                "long_name": "parameter with the largest total index",
                "flag_values": np.array([-1, 0, 1, 2], dtype=np.int8),
                "flag_meanings": "not_fitted " + " ".join(PARAMETER_NAMES),
            },
        ),
        "fit_status": (
            dims,
            status,
            {
                **one,
                "long_name": "verdict on the expansion (LOO error against "
                "sensitivity.loo_tolerance)",
                "flag_values": np.array([FIT_OK, FIT_POOR, FIT_NONE], dtype=np.int8),
                "flag_meanings": FIT_STATUS_MEANINGS,
            },
        ),
        "fit_reason": (dims, reason, {**one, "long_name": "verdict and reason in words"}),
    }
    for name in observables:
        unit = OBSERVABLES[name]
        data[f"{name}_pce_mean"] = (
            ("V0", "Omega"),
            means[name],
            {"units": unit, "long_name": f"mean of the {OBSERVABLE_NAMES[name]} (expansion)"},
        )
        data[f"{name}_pce_std"] = (
            ("V0", "Omega"),
            stds[name],
            {
                "units": unit,
                "long_name": f"standard deviation of the {OBSERVABLE_NAMES[name]} (expansion)",
            },
        )
    coords = {
        "observable": (
            "observable",
            np.array(list(observables), dtype=object),
            {"units": "1", "long_name": "observable whose variance is apportioned"},
        ),
        "parameter": (
            "parameter",
            np.array(list(PARAMETER_NAMES), dtype=object),
            {"units": "1", "long_name": "random bit-rock parameter (alpha_BR, Gamma_BR, mu_BR)"},
        ),
        "V0": stochastic["V0"],
        "Omega": stochastic["Omega"],
    }
    dataset = xr.Dataset(data, coords=coords)
    for extra in ("V0_m_per_h", "Omega_rpm"):
        if extra in stochastic.coords:
            dataset = dataset.assign_coords({extra: stochastic[extra]})
    dataset.attrs = {
        "title": "drillsim global sensitivity: Sobol' indices from polynomial chaos",
        "max_degree": np.int32(settings.max_degree),
        "loo_tolerance": float(settings.loo_tolerance),
        "laws": "; ".join(
            f"{n}: mean {laws.law(n).mean:g}, dispersion {laws.law(n).dispersion:g}"
            for n in PARAMETER_NAMES
        ),
        **{f"dispersion_{n}": float(laws.law(n).dispersion) for n in PARAMETER_NAMES},
        "n_realizations": np.int32(stochastic.sizes["realization"]),
        **{
            key: stochastic.attrs[key]
            for key in (
                "Conventions",
                "drillsim_version",
                "config_fingerprint",
                "source_fingerprint",
                "uncertainty",
            )
            if key in stochastic.attrs
        },
    }
    return dataset


#: Columns of the sensitivity summary table (results/sensitivity.csv).
SUMMARY_FIELDS: tuple[str, ...] = (
    "V0_m_per_h",
    "Omega_rpm",
    "observable",
    "S_alpha",
    "S_gamma",
    "S_mu",
    "ST_alpha",
    "ST_gamma",
    "ST_mu",
    "sum_S",
    "dominant",
    "loo_error",
    "degree",
    "n_samples",
    "verdict",
)


def summary_rows(dataset) -> list[dict[str, Any]]:
    """One row per (cell, observable) of a :func:`sensitivity_map` dataset."""
    rows = []
    parameters = [str(p) for p in dataset["parameter"].values]
    v0 = (
        dataset["V0_m_per_h"].values
        if "V0_m_per_h" in dataset.coords
        else dataset["V0"].values / M_PER_H
    )
    omega = (
        dataset["Omega_rpm"].values
        if "Omega_rpm" in dataset.coords
        else dataset["Omega"].values / RPM
    )
    for i in range(dataset.sizes["V0"]):
        for j in range(dataset.sizes["Omega"]):
            for k, name in enumerate(dataset["observable"].values):
                first = dataset["first_order"].values[k, i, j]
                total = dataset["total_order"].values[k, i, j]
                dominant = int(dataset["dominant_parameter"].values[k, i, j])
                row = {
                    "V0_m_per_h": float(v0[i]),
                    "Omega_rpm": float(omega[j]),
                    "observable": str(name),
                    "sum_S": float(np.sum(first)),
                    "dominant": parameters[dominant] if dominant >= 0 else "",
                    "loo_error": float(dataset["loo_error"].values[k, i, j]),
                    "degree": int(dataset["degree"].values[k, i, j]),
                    "n_samples": int(dataset["n_samples"].values[k, i, j]),
                    "verdict": str(dataset["fit_reason"].values[k, i, j]),
                }
                for p, parameter in enumerate(parameters):
                    row[f"S_{parameter}"] = float(first[p])
                    row[f"ST_{parameter}"] = float(total[p])
                rows.append(row)
    return rows

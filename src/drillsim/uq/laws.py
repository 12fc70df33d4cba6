"""Probabilistic model of the bit-rock interaction parameters (paper §3).

The three parameters of the bit-rock law (paper eqs. 5–6) are independent random
variables whose laws follow from the maximum-entropy principle:

* ``alpha`` — α_BR (s/m), Gamma law, paper eqs. 15–18;
* ``gamma`` — Γ_BR (N), Gamma law, same available information as α_BR;
* ``mu`` — μ_BR (dimensionless), Beta law on [0, 1], paper eqs. 19–22.

Each law is fixed by its mean ``m`` and its dispersion ``δ`` (coefficient of
variation, standard deviation / mean):

* Gamma: shape ``k = 1/δ²``, scale ``θ = δ² m`` (eq. 18);
* Beta: ``σ = δ m``, ``ν = m (1 − m)/σ² − 1``, ``a = m ν``, ``b = (1 − m) ν`` (eq. 22).

The ``uncertainty`` config section is checked by the schema (``config.schema.yaml``:
keys, types, ranges, designs; missing keys take its defaults,
:func:`drillsim.config.config_section`); what it cannot say is checked here and raises
:class:`drillsim.config.ConfigError` naming the key: finite numbers and the Beta law of
``mu`` having a density (ν > 0, a rule on its mean and dispersion together).

Realisations are reproducible one by one: for the ``random`` and ``sobol`` designs the
value of realisation ``i`` depends only on the study seed and on ``i``, never on how many
realisations are drawn, on the block size or on the job layout. The uniforms are drawn
with :class:`numpy.random.Generator` / :mod:`scipy.stats.qmc` and mapped through each
law's inverse CDF; chaospy's own ``seed=`` argument is never used because it reseeds
numpy's global generator.
"""

from __future__ import annotations

import inspect
import numbers
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import chaospy
import numpy as np
import scipy.stats
from scipy.stats import qmc

from drillsim.config import ConfigError, config_section, finite_number

#: Order of the random parameters: column ``j`` of a design's uniforms feeds law ``j``.
PARAMETER_NAMES: tuple[str, ...] = ("alpha", "gamma", "mu")

#: SI unit of each parameter.
PARAMETER_UNITS: dict[str, str] = {"alpha": "s/m", "gamma": "N", "mu": "1"}

#: Sampling designs accepted by :func:`design_uniforms`.
DESIGNS: tuple[str, ...] = ("random", "sobol", "lhs")

#: The design whose realisations are a Smolyak design's nodes and a few random check
#: points (:func:`collocation_parameters`), not samples of the laws.
COLLOCATION = "collocation"

#: The highest Smolyak level a realisation index is looked up in (the schema's maximum).
MAX_COLLOCATION_LEVEL = 4

_SECTION = "uncertainty"


@dataclass(frozen=True)
class ParameterLaw:
    """Mean and dispersion of one random bit-rock parameter.

    Parameters
    ----------
    name : str
        Parameter name, one of :data:`PARAMETER_NAMES`.
    mean : float
        Mean value ``m`` in SI units (s/m for alpha, N for gamma, 1 for mu).
    dispersion : float
        Dispersion ``δ`` = standard deviation / mean, in (0, 1).
    """

    name: str
    mean: float
    dispersion: float

    @property
    def standard_deviation(self) -> float:
        """Standard deviation ``σ = δ m``, in the parameter's SI unit."""
        return self.dispersion * self.mean


@dataclass(frozen=True)
class BitRockLaws:
    """The laws of the three independent bit-rock parameters (paper §3).

    Parameters
    ----------
    alpha : ParameterLaw
        Law of α_BR (s/m), Gamma distributed (eq. 18).
    gamma : ParameterLaw
        Law of Γ_BR (N), Gamma distributed (eq. 18 with Γ_BR's mean and dispersion).
    mu : ParameterLaw
        Law of μ_BR (1), Beta distributed on [0, 1] (eq. 22).
    """

    alpha: ParameterLaw
    gamma: ParameterLaw
    mu: ParameterLaw

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None) -> BitRockLaws:
        """Build and validate the laws from the ``uncertainty`` config section.

        Parameters
        ----------
        section : mapping or None
            The ``uncertainty`` section as loaded from YAML: ``alpha``, ``gamma``, ``mu``
            (each ``{mean, dispersion}``), ``seed`` and ``design``; missing keys take the
            schema's defaults.

        Returns
        -------
        BitRockLaws

        Raises
        ------
        drillsim.config.ConfigError
            One line naming the key: from the schema (an unknown or missing key, a wrong
            type, a mean ≤ 0, a dispersion outside (0, 1), a mean of mu ≥ 1), then a
            number that is not finite or a Beta law with ν ≤ 0.
        """
        return _laws(_checked_section(section))

    def law(self, name: str) -> ParameterLaw:
        """Return the law of parameter ``name`` (one of :data:`PARAMETER_NAMES`)."""
        if name not in PARAMETER_NAMES:
            raise ValueError(f"parameter: must be one of {PARAMETER_NAMES}, got {name!r}")
        return getattr(self, name)


@dataclass(frozen=True)
class UncertaintyStudy:
    """The whole ``uncertainty`` config section: laws, study seed and design.

    Parameters
    ----------
    laws : BitRockLaws
        Laws of the random bit-rock parameters.
    seed : int
        Study seed (≥ 0); realisation ``i`` uses the stream ``SeedSequence([seed, i])``.
    design : str
        Sampling design, one of :data:`DESIGNS` or :data:`COLLOCATION`.
    level : int
        ``collocation``: the Smolyak level l (the statistics are checked against l − 1).
    check_points : int
        ``collocation``: random realisations run beside the nodes, where the surrogate is
        checked against the simulator (:func:`collocation_parameters`).
    """

    laws: BitRockLaws
    seed: int
    design: str
    level: int = 1
    check_points: int = 2

    @property
    def is_collocation(self) -> bool:
        return self.design == COLLOCATION

    def design_size(self, n_realizations: int) -> int:
        """Realisations per cell: ``n_realizations`` (Monte Carlo) or the collocation
        design's check points and nodes (:func:`collocation_size`)."""
        if self.is_collocation:
            return collocation_size(self.laws, self.level, self.check_points)
        return int(n_realizations)

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None) -> UncertaintyStudy:
        """Build and validate the study from the ``uncertainty`` config section.

        Missing keys take the schema's defaults (as every section reader).

        Raises
        ------
        drillsim.config.ConfigError
            One line naming the key (see :meth:`BitRockLaws.from_config`).
        """
        section = _checked_section(section)
        return cls(
            laws=_laws(section),
            seed=int(section["seed"]),
            design=section["design"],
            level=int(section["level"]),
            check_points=int(section["check_points"]),
        )


# --------------------------------------------------------------------------- validation


def _checked_section(section: Mapping[str, Any] | None) -> dict[str, Any]:
    """The section checked by the schema (keys, types, ranges, designs), defaults filled."""
    return config_section({_SECTION: section}, _SECTION)


def _laws(section: Mapping[str, Any]) -> BitRockLaws:
    """The laws of a schema-checked section; the rules beyond the schema are here."""
    laws = {}
    for name in PARAMETER_NAMES:
        key = f"{_SECTION}.{name}"
        mean = finite_number(section[name]["mean"], f"{key}.mean")
        dispersion = finite_number(section[name]["dispersion"], f"{key}.dispersion")
        if name == "mu":
            nu = _beta_nu(mean, dispersion)
            if nu <= 0.0:
                raise ConfigError(
                    f"{key}.dispersion: too large for mean {mean} "
                    f"(Beta ν = m(1-m)/σ² - 1 = {nu:.4g} must be > 0)"
                )
        laws[name] = ParameterLaw(name=name, mean=mean, dispersion=dispersion)
    return BitRockLaws(**laws)


# ------------------------------------------------------------- arguments of the designs


def _parse_seed(value: Any, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{key}: must be an integer >= 0, got {type(value).__name__} {value!r}")
    if value < 0:
        raise ValueError(f"{key}: must be an integer >= 0, got {value}")
    return int(value)


def _parse_design(value: Any, key: str) -> str:
    if value not in DESIGNS:
        raise ValueError(f"{key}: must be one of {', '.join(DESIGNS)}, got {value!r}")
    return str(value)


# ----------------------------------------------------------------- law parametrisation


def _beta_nu(mean: float, dispersion: float) -> float:
    """ν = m(1 − m)/σ² − 1 with σ = δ m (paper eq. 22)."""
    sigma = dispersion * mean
    return mean * (1.0 - mean) / sigma**2 - 1.0


def gamma_shape_scale(law: ParameterLaw) -> tuple[float, float]:
    """Shape and scale of the maximum-entropy Gamma law (paper eq. 18).

    Parameters
    ----------
    law : ParameterLaw
        Mean ``m`` (SI unit of the parameter) and dispersion ``δ``.

    Returns
    -------
    shape : float
        ``k = 1/δ²`` (dimensionless).
    scale : float
        ``θ = δ² m``, in the parameter's unit; mean ``k θ = m``, std ``√k θ = δ m``.
    """
    return 1.0 / law.dispersion**2, law.dispersion**2 * law.mean


def beta_shape_parameters(law: ParameterLaw) -> tuple[float, float]:
    """Shape parameters ``(a, b)`` of the maximum-entropy Beta law on [0, 1] (eq. 22).

    Parameters
    ----------
    law : ParameterLaw
        Mean ``m`` in (0, 1) and dispersion ``δ``.

    Returns
    -------
    a, b : float
        ``a = m ν``, ``b = (1 − m) ν`` with ``ν = m(1 − m)/(δ m)² − 1``.
    """
    nu = _beta_nu(law.mean, law.dispersion)
    return law.mean * nu, (1.0 - law.mean) * nu


def chaospy_distributions(laws: BitRockLaws) -> dict[str, chaospy.Distribution]:
    """Marginal chaospy distributions of α_BR, Γ_BR and μ_BR.

    ``chaospy.Gamma(shape, scale)`` for alpha and gamma, ``chaospy.Beta(a, b)`` for mu.
    Note: chaospy's Beta ``pdf`` underflows (returns 0) for the paper's large shape
    parameters (a ≈ 2.4e4); use :func:`scipy_distributions` for densities. Its ``inv``
    is accurate and is what :func:`sample_realisations` uses.
    """
    alpha_shape, alpha_scale = gamma_shape_scale(laws.alpha)
    gamma_shape, gamma_scale = gamma_shape_scale(laws.gamma)
    mu_a, mu_b = beta_shape_parameters(laws.mu)
    return {
        "alpha": chaospy.Gamma(alpha_shape, alpha_scale),
        "gamma": chaospy.Gamma(gamma_shape, gamma_scale),
        "mu": chaospy.Beta(mu_a, mu_b),
    }


def joint_distribution(laws: BitRockLaws) -> chaospy.Distribution:
    """Joint law of the independent parameters, ``chaospy.J(alpha, gamma, mu)``."""
    marginals = chaospy_distributions(laws)
    return chaospy.J(*(marginals[name] for name in PARAMETER_NAMES))


def scipy_distributions(laws: BitRockLaws) -> dict[str, Any]:
    """Frozen :mod:`scipy.stats` distributions equal to :func:`chaospy_distributions`.

    Returns
    -------
    dict
        ``{"alpha": gamma(k, scale=θ), "gamma": gamma(k, scale=θ), "mu": beta(a, b)}``.
    """
    alpha_shape, alpha_scale = gamma_shape_scale(laws.alpha)
    gamma_shape, gamma_scale = gamma_shape_scale(laws.gamma)
    mu_a, mu_b = beta_shape_parameters(laws.mu)
    return {
        "alpha": scipy.stats.gamma(alpha_shape, scale=alpha_scale),
        "gamma": scipy.stats.gamma(gamma_shape, scale=gamma_scale),
        "mu": scipy.stats.beta(mu_a, mu_b),
    }


def nominal_parameters(laws: BitRockLaws) -> dict[str, float]:
    """Nominal (mean) bit-rock parameters used by the deterministic study.

    Returns
    -------
    dict
        ``{"alpha": m_α (s/m), "gamma": m_Γ (N), "mu": m_μ (1)}``.
    """
    return {name: laws.law(name).mean for name in PARAMETER_NAMES}


# ------------------------------------------------------------------------------ designs


def _validate_indices(indices: Any) -> np.ndarray:
    realisation_indices = np.asarray(indices)
    if realisation_indices.ndim == 0:
        realisation_indices = realisation_indices.reshape(1)
    if realisation_indices.ndim != 1:
        raise ValueError(f"indices: must be one-dimensional, got shape {realisation_indices.shape}")
    if realisation_indices.size and not np.issubdtype(realisation_indices.dtype, np.integer):
        raise ValueError(f"indices: must be integers, got dtype {realisation_indices.dtype}")
    realisation_indices = realisation_indices.astype(np.int64)
    if realisation_indices.size and realisation_indices.min() < 0:
        raise ValueError(f"indices: must be >= 0, got {realisation_indices.min()}")
    return realisation_indices


def _random_uniforms(indices: np.ndarray, seed: int) -> np.ndarray:
    """One independent PCG64 stream per realisation, keyed by ``[seed, i]``."""
    uniforms = np.empty((indices.size, len(PARAMETER_NAMES)))
    for row, index in enumerate(indices):
        stream = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, int(index)])))
        uniforms[row] = stream.random(len(PARAMETER_NAMES))
    return uniforms


def _qmc_rng_kwargs(engine: type, seed: int) -> dict[str, Any]:
    # scipy >= 1.15 names the argument `rng`, older releases `seed`; a Generator built
    # from the seed gives the same points under both names.
    generator = np.random.default_rng(seed)
    if "rng" in _parameters_of(engine):
        return {"rng": generator}
    return {"seed": generator}


def _parameters_of(engine: type) -> set[str]:
    return set(inspect.signature(engine).parameters)


def _sobol_uniforms(indices: np.ndarray, seed: int) -> np.ndarray:
    """Point ``i`` of one scrambled Sobol' sequence (d = 3) per realisation ``i``."""
    if indices.size == 0:
        return np.empty((0, len(PARAMETER_NAMES)))
    first, last = int(indices.min()), int(indices.max())
    engine = qmc.Sobol(d=len(PARAMETER_NAMES), scramble=True, **_qmc_rng_kwargs(qmc.Sobol, seed))
    if first > 0:  # scipy's fast_forward(0) overflows
        engine.fast_forward(first)
    with warnings.catch_warnings():
        # Points are used as an indexed stream; balance holds for N = 2^k from index 0.
        warnings.filterwarnings("ignore", message=".*balance properties of Sobol.*")
        block = engine.random(last - first + 1)
    return block[indices - first]


def _lhs_uniforms(indices: np.ndarray, seed: int, design_size: int) -> np.ndarray:
    """Rows of one Latin hypercube of ``design_size`` points (depends on the size)."""
    engine = qmc.LatinHypercube(d=len(PARAMETER_NAMES), **_qmc_rng_kwargs(qmc.LatinHypercube, seed))
    return engine.random(design_size)[indices]


def design_uniforms(
    indices: Any, seed: int, design: str = "random", design_size: int | None = None
) -> np.ndarray:
    """Uniforms in [0, 1)³ of the given realisations; column order :data:`PARAMETER_NAMES`.

    Parameters
    ----------
    indices : array_like of int
        Realisation indices (≥ 0), in any order, repeats allowed.
    seed : int
        Study seed (≥ 0).
    design : {"random", "sobol", "lhs"}
        ``random``: 3 uniforms from ``Generator(PCG64(SeedSequence([seed, i])))``;
        ``sobol``: point ``i`` of a scrambled Sobol' sequence seeded by ``seed``;
        ``lhs``: row ``i`` of a Latin hypercube of ``design_size`` points.
    design_size : int, optional
        Total number of realisations N. Required by ``lhs``, whose row ``i`` changes
        with N; for ``random`` and ``sobol`` it only checks that indices are < N.

    Returns
    -------
    numpy.ndarray
        Shape ``(len(indices), 3)``.
    """
    realisation_indices = _validate_indices(indices)
    seed = _parse_seed(seed, "seed")
    design = _parse_design(design, "design")
    if design_size is not None:
        design_size = _parse_seed(design_size, "design_size")
        if realisation_indices.size and realisation_indices.max() >= design_size:
            raise ValueError(
                f"indices: must be < design_size = {design_size}, got {realisation_indices.max()}"
            )
    if design == "random":
        return _random_uniforms(realisation_indices, seed)
    if design == "sobol":
        return _sobol_uniforms(realisation_indices, seed)
    if design_size is None:
        raise ValueError(
            "design_size: required for design 'lhs' (a Latin hypercube's point i depends "
            "on the number of points N)"
        )
    return _lhs_uniforms(realisation_indices, seed, design_size)


def sample_realisations(
    laws: BitRockLaws,
    indices: Any,
    seed: int,
    design: str = "random",
    design_size: int | None = None,
) -> dict[str, np.ndarray]:
    """Draw the bit-rock parameters of the given realisations (paper §3).

    The uniforms of :func:`design_uniforms` are mapped through each law's inverse CDF
    (chaospy ``inv``; identical to :mod:`scipy.stats` ``ppf``). For ``random`` and
    ``sobol``, realisation ``i`` is the same whatever the total number of realisations,
    the block size or the job layout; for ``lhs`` it depends on ``design_size``.

    Parameters
    ----------
    laws : BitRockLaws
        Laws of α_BR, Γ_BR, μ_BR.
    indices : array_like of int
        Realisation indices (≥ 0).
    seed : int
        Study seed (≥ 0), the ``uncertainty.seed`` config entry.
    design : {"random", "sobol", "lhs"}
        Sampling design, the ``uncertainty.design`` config entry.
    design_size : int, optional
        Number of realisations N of the study; required for ``lhs``.

    Returns
    -------
    dict of numpy.ndarray
        ``alpha`` (s/m), ``gamma`` (N), ``mu`` (1), each of shape ``(len(indices),)``
        and aligned with ``indices``.
    """
    uniforms = design_uniforms(indices, seed, design, design_size)
    marginals = chaospy_distributions(laws)
    return {
        name: np.asarray(marginals[name].inv(uniforms[:, column]), dtype=float).reshape(-1)
        for column, name in enumerate(PARAMETER_NAMES)
    }


# -------------------------------------------------------------------- collocation design


def collocation_size(laws: BitRockLaws, level: int, check_points: int) -> int:
    """Realisations of a collocation cell: the check points and the nested nodes of the
    Smolyak designs up to ``level`` (1 + 6 at level 1, 28 at level 2, in three dimensions).
    """
    from drillsim.uq.quadrature import nested_nodes

    return int(check_points) + len(nested_nodes(joint_distribution(laws), level))


def collocation_parameters(
    laws: BitRockLaws, indices: Any, seed: int, level: int, check_points: int
) -> dict[str, np.ndarray]:
    """The bit-rock parameters of realisations of ``uncertainty.design: collocation``.

    Realisations 0 … K − 1 (K = ``check_points``) are the ``random`` design's realisations
    0 … K − 1 (the same as a Monte Carlo study's); realisation K + j is node j of
    :func:`drillsim.uq.quadrature.nested_nodes`: the mean first, then the nodes
    each Smolyak level adds. Node j is the same whatever the level, so raising the level
    adds realisations and leaves the others' parameters (and their cached runs) as they
    were; ``level`` is where the look-up starts (a higher index is looked up at the
    levels above, up to :data:`MAX_COLLOCATION_LEVEL`).

    Returns
    -------
    dict of numpy.ndarray
        As :func:`sample_realisations`.
    """
    from drillsim.uq.quadrature import nested_nodes

    realisation_indices = _validate_indices(indices)
    check_points = _parse_seed(check_points, "check_points")
    distribution = joint_distribution(laws)
    nodes = nested_nodes(distribution, level)
    highest = int(realisation_indices.max()) if realisation_indices.size else 0
    while highest >= check_points + len(nodes) and level < MAX_COLLOCATION_LEVEL:
        level += 1  # node j is the same at every level that has it
        nodes = nested_nodes(distribution, level)
    if highest >= check_points + len(nodes):
        raise ValueError(
            f"indices: must be < {check_points + len(nodes)} (the level-{level} design's "
            f"{len(nodes)} nodes and {check_points} check points), got {highest}"
        )
    is_check = realisation_indices < check_points
    values = np.empty((realisation_indices.size, len(PARAMETER_NAMES)))
    if np.any(is_check):
        checks = sample_realisations(laws, realisation_indices[is_check], seed, "random")
        values[is_check] = np.column_stack([checks[name] for name in PARAMETER_NAMES])
    values[~is_check] = nodes[realisation_indices[~is_check] - check_points]
    return {name: values[:, column].copy() for column, name in enumerate(PARAMETER_NAMES)}


def study_parameters(
    study: UncertaintyStudy, indices: Any, n_realizations: int | None = None
) -> dict[str, np.ndarray]:
    """The parameters of realisations ``indices`` of a study, whatever its design:
    :func:`collocation_parameters` or :func:`sample_realisations` (``n_realizations``, the
    design size, for ``lhs``)."""
    if study.is_collocation:
        return collocation_parameters(
            study.laws, indices, study.seed, study.level, study.check_points
        )
    design_size = n_realizations if study.design == "lhs" else None
    return sample_realisations(study.laws, indices, study.seed, study.design, design_size)

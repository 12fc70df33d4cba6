"""Optima of the rate of penetration on the aggregated maps (paper §4).

The maps are :class:`xarray.Dataset` objects with dimensions ``V0`` (m/s) and ``Omega``
(rad/s), plus ``realization`` for the stochastic study, holding ``rop`` (m/s),
``efficiency`` (1), ``max_von_mises`` (Pa) and ``status`` (int8, 0 = ok).

* :func:`deterministic_optimum` — max rop subject to UTS − max σ_VM ≥ 0 (eqs. 23–24);
  also the efficiency optimum (§4, Fig. 3).
* :func:`cell_statistics` — per-cell E[ROP], P(constraint met) and quantiles, with
  Monte Carlo intervals.
* :func:`robust_optimum` — max E[ROP] subject to P(UTS − max σ_VM ≥ 0) ≥ 1 − P_risk
  (eqs. 25–27), with a verdict on whether the decision survives Monte Carlo error.
* :func:`compare_with_paper` — our optima against the numbers reported in the paper.

Everything is SI inside; m/h and rpm appear only in the reported fields whose names say
so (``*_m_per_h``, ``*_rpm``) and in the comparison table.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import xarray as xr

from drillsim import quantities
from drillsim.analysis import decisions
from drillsim.analysis.statistics import (
    constraint_met,
    mean_with_interval,
    quantiles,
    wilson_interval,
)
from drillsim.units import M_PER_H, RPM

_GRID_DIMS: tuple[str, str] = ("V0", "Omega")
_REALIZATION_DIM = "realization"
_OBSERVABLES: tuple[str, ...] = ("rop", "efficiency", "max_von_mises")
_OBJECTIVE_UNITS: dict[str, tuple[str, str, float]] = {
    # objective: (SI unit, display unit, display value per SI value)
    "rop": ("m s-1", "m h-1", 1.0 / M_PER_H),
    "efficiency": ("1", "%", 100.0),
}

#: Results reported by Cunha Jr, Soize & Sampaio (2015), in SI units. The objective
#: values are approximate ("≈" in the paper); the operating points are exact.
PAPER_RESULTS: dict[str, dict[str, Any]] = {
    "efficiency_optimum": {
        "objective": "efficiency",
        "V0": 1.0 / 144.0,  # m/s = 25 m/h
        "Omega": 5.0 * math.pi / 3.0,  # rad/s = 50 rpm
        "value": 0.16,  # E ≈ 16 %
    },
    "deterministic_rop_optimum": {
        "objective": "rop",
        "V0": 7.0 / 720.0,  # m/s = 35 m/h
        "Omega": 2.0 * math.pi,  # rad/s = 60 rpm
        "value": 90.0 * M_PER_H,  # rop ≈ 90 m/h
    },
    "robust_rop_optimum": {
        "objective": "mean_rop",
        "V0": 1.0 / 90.0,  # m/s = 40 m/h
        "Omega": 7.0 * math.pi / 3.0,  # rad/s = 70 rpm
        "value": 58.0 * M_PER_H,  # E[ROP] ≈ 58 m/h
    },
}

#: Column names of the table returned by :func:`compare_with_paper`.
COMPARISON_FIELDS: tuple[str, ...] = ("result", "quantity", "unit", "paper", "ours", "difference")


# --------------------------------------------------------------------------- validation


def _check_uts(uts: float) -> float:
    if not np.isfinite(uts) or uts <= 0.0:
        raise ValueError(f"uts: must be a finite stress > 0 Pa, got {uts}")
    return float(uts)


def _check_dataset(ds: xr.Dataset, variables: tuple[str, ...], dims: tuple[str, ...]) -> None:
    for dim in dims:
        if dim not in ds.coords:
            raise ValueError(f"ds: missing coordinate {dim!r} (dims must be {dims})")
    for name in variables:
        if name not in ds.data_vars:
            raise ValueError(f"ds: missing variable {name!r}")
        if set(ds[name].dims) != set(dims):
            raise ValueError(f"ds.{name}: dims must be {dims}, got {ds[name].dims}")


def _grid_values(ds: xr.Dataset, name: str, dims: tuple[str, ...]) -> np.ndarray:
    return ds[name].transpose(*dims).values


# ------------------------------------------------------------------- cells and margins


def failed_realisations(ds: xr.Dataset) -> xr.DataArray:
    """Cells/realisations whose simulation failed: ``status`` ≠ 0 or a NaN observable.

    Parameters
    ----------
    ds : xarray.Dataset
        Map with ``status`` and the observables ``rop``, ``efficiency``,
        ``max_von_mises``.

    Returns
    -------
    xarray.DataArray of bool
        Same dims as ``ds.status``.
    """
    failed = ds["status"] != 0
    for name in _OBSERVABLES:
        if name in ds.data_vars:
            failed = failed | ~np.isfinite(ds[name])
    return failed.rename("failed")


def stress_margin(ds: xr.Dataset, uts: float) -> xr.DataArray:
    """Structural margin UTS − max_{x,t} σ_VM (paper eqs. 24 and 26).

    Parameters
    ----------
    ds : xarray.Dataset
        Map with ``max_von_mises`` (Pa) and ``status``.
    uts : float
        Ultimate tensile strength, Pa (the paper uses 650e6 Pa).

    Returns
    -------
    xarray.DataArray
        Margin in Pa, same dims as ``max_von_mises``; NaN where the simulation failed
        (``status`` ≠ 0), so a failed run never looks feasible.
    """
    uts = _check_uts(uts)
    margin = (uts - ds["max_von_mises"]).where(ds["status"] == 0)
    margin.attrs = {"units": "Pa", "long_name": "UTS minus maximum von Mises stress"}
    return margin.rename("stress_margin")


# ------------------------------------------------------------------------ deterministic


@dataclass(frozen=True)
class DeterministicOptimum:
    """Optimum of a deterministic map over its feasible cells.

    Attributes
    ----------
    objective : str
        ``"rop"`` or ``"efficiency"``.
    V0 : float
        Imposed axial velocity at the optimum, m/s.
    Omega : float
        Imposed rotation speed at the optimum, rad/s.
    V0_m_per_h : float
        ``V0`` in m/h.
    Omega_rpm : float
        ``Omega`` in rpm.
    value : float
        Objective at the optimum, SI (m/s for rop, 1 for efficiency).
    value_display : float
        Objective in display units (m/h for rop, % for efficiency).
    display_unit : str
        Unit of ``value_display``.
    stress_margin : float
        UTS − max σ_VM at the optimum, Pa.
    n_feasible : int
        Number of feasible cells.
    n_cells : int
        Number of cells of the map.
    stress_limit_enforced : bool
        Whether feasibility required UTS − max σ_VM ≥ 0.
    runner_up_V0_m_per_h, runner_up_Omega_rpm : float
        The feasible cell with the second largest objective (NaN if none).
    difference : float
        Objective at the optimum minus at the runner-up, SI.
    resolution : float
        The practical resolution of the objective, SI (:mod:`drillsim.analysis.decisions`).
    decision : str
        ``decisive`` / ``not distinguishable`` (a nominal map has no Monte Carlo interval:
        a difference of at least the resolution is decisive).
    """

    objective: str
    V0: float
    Omega: float
    V0_m_per_h: float
    Omega_rpm: float
    value: float
    value_display: float
    display_unit: str
    stress_margin: float
    n_feasible: int
    n_cells: int
    stress_limit_enforced: bool
    runner_up_V0_m_per_h: float = math.nan
    runner_up_Omega_rpm: float = math.nan
    difference: float = math.nan
    resolution: float = 0.0
    decision: str = "not decisive"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python dict (for YAML/JSON output)."""
        return asdict(self)


def _argmax_over(values: np.ndarray, feasible: np.ndarray) -> tuple[int, int]:
    """Grid indices of the largest value among feasible cells (first one on ties)."""
    masked = np.where(feasible, values, -np.inf)
    return np.unravel_index(int(np.argmax(masked)), values.shape)


def deterministic_optimum(
    ds: xr.Dataset,
    uts: float,
    objective: str = "rop",
    enforce_stress_limit: bool = True,
    resolution: float = 0.0,
) -> DeterministicOptimum:
    """Maximise a deterministic objective over the map (paper eqs. 23–24).

    A cell is feasible when its simulation succeeded (``status`` = 0, finite
    observables) and, if ``enforce_stress_limit``, UTS − max σ_VM ≥ 0. The optimum is
    the feasible cell with the largest objective (the first in (V0, Omega) order on
    ties).

    Parameters
    ----------
    ds : xarray.Dataset
        Deterministic map, dims (V0, Omega), with ``rop``, ``efficiency``,
        ``max_von_mises`` and ``status``.
    uts : float
        Ultimate tensile strength, Pa.
    objective : {"rop", "efficiency"}
        Variable to maximise.
    enforce_stress_limit : bool
        Apply the structural constraint (eq. 24). The paper's efficiency optimum is
        stated without it; the rop optimum with it.
    resolution : float
        Practical resolution of the objective (SI): a smaller lead over the runner-up is
        "not distinguishable".

    Returns
    -------
    DeterministicOptimum

    Raises
    ------
    ValueError
        If the map is malformed, has a ``realization`` dimension, or no cell is feasible.
    """
    uts = _check_uts(uts)
    if objective not in _OBJECTIVE_UNITS:
        raise ValueError(f"objective: must be one of {tuple(_OBJECTIVE_UNITS)}, got {objective!r}")
    if _REALIZATION_DIM in ds.dims:
        raise ValueError(
            "ds: has a 'realization' dimension; use cell_statistics and robust_optimum"
        )
    _check_dataset(ds, (objective, "max_von_mises", "status"), _GRID_DIMS)
    margin_map = stress_margin(ds, uts)
    feasible = ~failed_realisations(ds)
    if enforce_stress_limit:
        feasible = feasible & (margin_map >= 0.0)
    feasible_cells = feasible.transpose(*_GRID_DIMS).values
    n_feasible = int(feasible_cells.sum())
    if n_feasible == 0:
        condition = "status 0 and UTS - max von Mises >= 0" if enforce_stress_limit else "status 0"
        raise ValueError(f"ds: no feasible cell for objective {objective!r} (needs {condition})")
    values = _grid_values(ds, objective, _GRID_DIMS)
    i, j = _argmax_over(values, feasible_cells)
    others = feasible_cells.copy()
    others[i, j] = False
    runner = _argmax_over(values, others) if others.any() else None
    difference = float(values[i, j] - values[runner]) if runner else math.nan
    v0 = float(ds["V0"].values[i])
    omega = float(ds["Omega"].values[j])
    _, display_unit, display_factor = _OBJECTIVE_UNITS[objective]
    return DeterministicOptimum(
        objective=objective,
        V0=v0,
        Omega=omega,
        V0_m_per_h=v0 / M_PER_H,
        Omega_rpm=omega / RPM,
        value=float(values[i, j]),
        value_display=float(values[i, j]) * display_factor,
        display_unit=display_unit,
        stress_margin=float(margin_map.transpose(*_GRID_DIMS).values[i, j]),
        n_feasible=n_feasible,
        n_cells=int(values.size),
        stress_limit_enforced=bool(enforce_stress_limit),
        runner_up_V0_m_per_h=float(ds["V0"].values[runner[0]]) / M_PER_H if runner else math.nan,
        runner_up_Omega_rpm=float(ds["Omega"].values[runner[1]]) / RPM if runner else math.nan,
        difference=difference,
        resolution=float(resolution),
        decision=decisions.decision(difference, difference, difference, resolution),
    )


# --------------------------------------------------------------------------- stochastic


def _with_attrs(values: np.ndarray, dims: tuple[str, ...], units: str, long_name: str) -> tuple:
    return (dims, values, {"units": units, "long_name": long_name})


def _grid_coords(ds: xr.Dataset) -> dict[str, xr.DataArray]:
    default_units = {"V0": "m s-1", "Omega": "rad s-1"}
    default_names = {"V0": "imposed axial velocity", "Omega": "imposed rotation speed"}
    coords = {}
    for dim in _GRID_DIMS:
        attrs = {"units": default_units[dim], "long_name": default_names[dim]}
        attrs.update(ds[dim].attrs)
        coords[dim] = xr.DataArray(ds[dim].values, dims=(dim,), attrs=attrs)
    return coords


def cell_statistics(
    ds: xr.Dataset,
    uts: float,
    confidence: float = 0.95,
    probs: tuple[float, ...] = (0.05, 0.5, 0.95),
) -> xr.Dataset:
    """Monte Carlo statistics of each grid cell (paper eqs. 25–27).

    Failed realisations (``status`` ≠ 0 or any NaN observable) are excluded from the
    mean and the quantiles and counted in ``n_failed``; in ``p_constraint`` they count
    as violations of UTS − max σ_VM ≥ 0.

    Parameters
    ----------
    ds : xarray.Dataset
        Stochastic map, dims (V0, Omega, realization), with ``rop`` (m/s),
        ``efficiency`` (1), ``max_von_mises`` (Pa) and ``status``.
    uts : float
        Ultimate tensile strength, Pa.
    confidence : float
        Level of the Student-t interval of E[ROP] and of the Wilson interval of
        P(constraint met).
    probs : tuple of float
        Probabilities of the reported quantiles.

    Returns
    -------
    xarray.Dataset
        Dims (V0, Omega) and ``quantile``. Variables ``mean_rop``, ``mean_rop_se``,
        ``mean_rop_low``, ``mean_rop_high`` (m/s); ``p_constraint``,
        ``p_constraint_low``, ``p_constraint_high`` (1); ``rop_quantiles``,
        ``efficiency_quantiles``, ``max_von_mises_quantiles``; ``n_realizations``,
        ``n_failed``, ``n_constraint_met``. Attributes ``uts`` (Pa) and ``confidence``.
    """
    uts = _check_uts(uts)
    dims = _GRID_DIMS + (_REALIZATION_DIM,)
    _check_dataset(ds, _OBSERVABLES + ("status",), dims)
    failed = failed_realisations(ds).transpose(*dims).values
    observed = {
        name: np.where(failed, np.nan, _grid_values(ds, name, dims)) for name in _OBSERVABLES
    }
    n_realizations = failed.shape[-1]
    rop_estimate = mean_with_interval(observed["rop"], confidence, axis=-1)
    met = constraint_met(observed["max_von_mises"], uts) & ~failed
    n_met = met.sum(axis=-1)
    p_low, p_high = wilson_interval(n_met, n_realizations, confidence)
    p_constraint = n_met / n_realizations if n_realizations else np.full(n_met.shape, np.nan)

    level = f"{100 * confidence:g} %"

    def on_grid(values: np.ndarray, units: str, long_name: str) -> tuple:
        return _with_attrs(values, _GRID_DIMS, units, long_name)

    def on_quantiles(name: str, units: str, long_name: str) -> tuple:
        by_quantile = np.moveaxis(quantiles(observed[name], probs, axis=-1), 0, -1)
        return _with_attrs(by_quantile, _GRID_DIMS + ("quantile",), units, long_name)

    def count(values: np.ndarray, long_name: str) -> tuple:
        return on_grid(np.asarray(values, dtype=np.int64), "1", long_name)

    data_vars = {
        "mean_rop": on_grid(rop_estimate.mean, "m s-1", "expected rate of penetration E[ROP]"),
        "mean_rop_se": on_grid(rop_estimate.standard_error, "m s-1", "standard error of E[ROP]"),
        "mean_rop_low": on_grid(
            rop_estimate.low, "m s-1", f"lower {level} Student-t bound of E[ROP]"
        ),
        "mean_rop_high": on_grid(
            rop_estimate.high, "m s-1", f"upper {level} Student-t bound of E[ROP]"
        ),
        "p_constraint": on_grid(p_constraint, "1", "probability that UTS - max von Mises >= 0"),
        "p_constraint_low": on_grid(p_low, "1", f"lower {level} Wilson bound of p_constraint"),
        "p_constraint_high": on_grid(p_high, "1", f"upper {level} Wilson bound of p_constraint"),
        "rop_quantiles": on_quantiles("rop", "m s-1", "quantiles of rate of penetration"),
        "efficiency_quantiles": on_quantiles("efficiency", "1", "quantiles of efficiency"),
        "max_von_mises_quantiles": on_quantiles(
            "max_von_mises", "Pa", "quantiles of maximum von Mises stress"
        ),
        "n_realizations": count(np.full(n_met.shape, n_realizations), "number of realisations"),
        "n_failed": count(failed.sum(axis=-1), "number of failed realisations"),
        "n_constraint_met": count(n_met, "number of realisations with UTS - max von Mises >= 0"),
    }
    # Monte Carlo means and intervals of the other observables of the one table
    # (efficiency, stress, the drilling indices).
    for name in quantities.statistics_variables():
        if name not in ds:
            continue
        q = quantities.BY_NAME[name]
        values = np.where(failed, np.nan, _grid_values(ds, name, dims))
        estimate = mean_with_interval(values, confidence, axis=-1)
        short = q.long_name.split(":")[0].split(",")[0]
        data_vars[f"mean_{name}"] = on_grid(estimate.mean, q.units, f"Monte Carlo mean of {short}")
        data_vars[f"mean_{name}_low"] = on_grid(
            estimate.low, q.units, f"lower {level} Student-t bound of the mean of {short}"
        )
        data_vars[f"mean_{name}_high"] = on_grid(
            estimate.high, q.units, f"upper {level} Student-t bound of the mean of {short}"
        )
    coords = _grid_coords(ds)
    coords["quantile"] = xr.DataArray(
        np.asarray(probs, dtype=float),
        dims=("quantile",),
        attrs={"units": "1", "long_name": "probability level"},
    )
    return xr.Dataset(
        data_vars,
        coords=coords,
        attrs={"uts": uts, "uts_units": "Pa", "confidence": float(confidence)},
    )


@dataclass(frozen=True)
class CellEstimate:
    """Monte Carlo estimates at one grid cell.

    Attributes
    ----------
    V0, Omega : float
        Operating point, m/s and rad/s.
    V0_m_per_h, Omega_rpm : float
        The same in m/h and rpm.
    mean_rop, mean_rop_low, mean_rop_high : float
        E[ROP] and its interval, m/s.
    mean_rop_m_per_h : float
        E[ROP] in m/h.
    p_constraint, p_constraint_low, p_constraint_high : float
        P(UTS − max σ_VM ≥ 0) and its Wilson interval.
    """

    V0: float
    Omega: float
    V0_m_per_h: float
    Omega_rpm: float
    mean_rop: float
    mean_rop_low: float
    mean_rop_high: float
    mean_rop_m_per_h: float
    p_constraint: float
    p_constraint_low: float
    p_constraint_high: float


def _cell_estimate(stats: xr.Dataset, i: int, j: int) -> CellEstimate:
    def at(name: str) -> float:
        return float(stats[name].transpose(*_GRID_DIMS).values[i, j])

    v0 = float(stats["V0"].values[i])
    omega = float(stats["Omega"].values[j])
    return CellEstimate(
        V0=v0,
        Omega=omega,
        V0_m_per_h=v0 / M_PER_H,
        Omega_rpm=omega / RPM,
        mean_rop=at("mean_rop"),
        mean_rop_low=at("mean_rop_low"),
        mean_rop_high=at("mean_rop_high"),
        mean_rop_m_per_h=at("mean_rop") / M_PER_H,
        p_constraint=at("p_constraint"),
        p_constraint_low=at("p_constraint_low"),
        p_constraint_high=at("p_constraint_high"),
    )


@dataclass(frozen=True)
class RobustOptimum:
    """Solution of the robust problem (paper eq. 27) with its Monte Carlo verdicts.

    Attributes
    ----------
    optimum : CellEstimate
        Feasible cell with the largest E[ROP].
    runner_up : CellEstimate or None
        Feasible cell with the second largest E[ROP] (None if only one is feasible).
    decisive : bool
        True when the optimum's lower bound exceeds the runner-up's upper bound (or
        there is no runner-up): Monte Carlo error cannot swap the two.
    verdict : str
        ``"decisive"`` or ``"not decisive"``.
    p_risk : float
        Accepted risk P_risk.
    constraint_met_with_confidence : bool
        Whether the Wilson lower bound of P(constraint met) at the optimum is also
        ≥ 1 − P_risk (feasibility itself is judged on the point estimate).
    feasible_cells : tuple of (float, float)
        (V0 m/s, Omega rad/s) of every feasible cell.
    n_feasible : int
        Number of feasible cells.
    n_cells : int
        Number of cells of the grid.
    paired_difference : dict or None
        With the per-realisation samples: the mean of ROP(optimum) − ROP(runner-up) over
        the realisations that succeeded in both cells, with its Student-t interval (m/s):
        keys ``mean``, ``low``, ``high``, ``n``.
    paired_decisive : bool or None
        Whether that paired interval lies above zero. Every cell sees the same
        realisations (common random numbers), so the paired difference cancels the
        realisation-to-realisation spread that the two separate intervals carry: a
        sharper test than ``decisive``.
    difference, difference_low, difference_high : float
        E[ROP](optimum) − E[ROP](runner-up) and its interval (the paired one when the
        samples are given, else from the two separate intervals), m/s.
    resolution : float
        Practical rop resolution, m/s.
    decision : str
        :func:`drillsim.analysis.decisions.decision` of that difference: ``decisive``,
        ``not decisive`` or ``not distinguishable``.
    """

    optimum: CellEstimate
    runner_up: CellEstimate | None
    decisive: bool
    verdict: str
    p_risk: float
    constraint_met_with_confidence: bool
    feasible_cells: tuple[tuple[float, float], ...]
    n_feasible: int
    n_cells: int
    paired_difference: dict[str, float] | None = None
    paired_decisive: bool | None = None
    difference: float = math.nan
    difference_low: float = math.nan
    difference_high: float = math.nan
    resolution: float = 0.0
    decision: str = "not decisive"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python dict (for YAML/JSON output); tuples become lists."""
        report = asdict(self)
        report["feasible_cells"] = [list(cell) for cell in self.feasible_cells]
        return report


def paired_rop_difference(
    samples: xr.Dataset,
    first: tuple[float, float],
    second: tuple[float, float],
    confidence: float = 0.95,
) -> dict[str, float]:
    """Mean and Student-t interval of ROP(first) − ROP(second), realisation by realisation.

    Parameters
    ----------
    samples : xarray.Dataset
        Per-realisation map (dims V0, Omega, realization) with ``rop`` and ``status``.
    first, second : (float, float)
        Cells as (V0 m/s, Omega rad/s).
    confidence : float
        Two-sided level of the interval.

    Returns
    -------
    dict
        ``mean``, ``low``, ``high`` (m/s) and ``n``, the realisations that succeeded in
        both cells.
    """
    _check_dataset(samples, ("rop", "status"), _GRID_DIMS + (_REALIZATION_DIM,))
    failed = failed_realisations(samples)
    rop = samples["rop"].where(~failed)

    def at(cell):
        return rop.sel(V0=cell[0], Omega=cell[1]).transpose(_REALIZATION_DIM).values

    difference = at(first) - at(second)
    estimate = mean_with_interval(difference, confidence)
    return {
        "mean": float(estimate.mean),
        "low": float(estimate.low),
        "high": float(estimate.high),
        "n": int(np.isfinite(difference).sum()),
    }


def robust_optimum(
    stats: xr.Dataset,
    p_risk: float = 0.10,
    samples: xr.Dataset | None = None,
    confidence: float = 0.95,
    resolution: float = 0.0,
) -> RobustOptimum:
    """Maximise E[ROP] subject to P(UTS − max σ_VM ≥ 0) ≥ 1 − P_risk (paper eq. 27).

    A cell is feasible when ``p_constraint ≥ 1 − p_risk`` and E[ROP] is finite. The
    decision is "decisive" when the optimum's E[ROP] interval lies entirely above the
    runner-up's (``mean_rop_low`` of the optimum > ``mean_rop_high`` of the runner-up).

    Parameters
    ----------
    stats : xarray.Dataset
        Output of :func:`cell_statistics`.
    p_risk : float
        Accepted risk in (0, 1); the paper uses 0.10.
    samples : xarray.Dataset, optional
        The per-realisation map; when given, the optimum is also compared with the
        runner-up realisation by realisation (:func:`paired_rop_difference`).
    confidence : float
        Level of the paired interval.
    resolution : float
        Practical rop resolution, m/s: a smaller lead over the runner-up is "not
        distinguishable".

    Returns
    -------
    RobustOptimum

    Raises
    ------
    ValueError
        If ``p_risk`` is out of range, ``stats`` is malformed or no cell is feasible.
    """
    if not 0.0 < p_risk < 1.0:
        raise ValueError(f"p_risk: must be in (0, 1), got {p_risk}")
    required = ("mean_rop", "mean_rop_low", "mean_rop_high", "p_constraint", "p_constraint_low")
    _check_dataset(stats, required, _GRID_DIMS)
    mean_rop = _grid_values(stats, "mean_rop", _GRID_DIMS)
    p_constraint = _grid_values(stats, "p_constraint", _GRID_DIMS)
    with np.errstate(invalid="ignore"):
        # A tolerance so that, e.g., 3 of 10 meets 1 − 0.7 despite 1 − 0.7 = 0.30000000000000004.
        feasible = np.isfinite(mean_rop) & (p_constraint >= 1.0 - p_risk - 1e-12)
    n_feasible = int(feasible.sum())
    if n_feasible == 0:
        raise ValueError(
            f"stats: no cell satisfies P(UTS - max von Mises >= 0) >= 1 - p_risk = {1.0 - p_risk:g}"
        )
    best = _argmax_over(mean_rop, feasible)
    optimum = _cell_estimate(stats, *best)
    others = feasible.copy()
    others[best] = False
    runner_up = _cell_estimate(stats, *_argmax_over(mean_rop, others)) if others.any() else None
    decisive = runner_up is None or optimum.mean_rop_low > runner_up.mean_rop_high
    paired, paired_decisive = None, None
    if samples is not None and runner_up is not None:
        paired = paired_rop_difference(
            samples, (optimum.V0, optimum.Omega), (runner_up.V0, runner_up.Omega), confidence
        )
        paired_decisive = bool(paired["low"] > 0.0)
    if runner_up is None:
        difference = low = high = math.nan
    elif paired is not None:
        difference, low, high = paired["mean"], paired["low"], paired["high"]
    else:
        difference = optimum.mean_rop - runner_up.mean_rop
        low = optimum.mean_rop_low - runner_up.mean_rop_high
        high = optimum.mean_rop_high - runner_up.mean_rop_low
    v0_values, omega_values = stats["V0"].values, stats["Omega"].values
    feasible_cells = tuple(
        (float(v0_values[i]), float(omega_values[j])) for i, j in zip(*np.nonzero(feasible))
    )
    return RobustOptimum(
        optimum=optimum,
        runner_up=runner_up,
        decisive=bool(decisive),
        verdict="decisive" if decisive else "not decisive",
        p_risk=float(p_risk),
        constraint_met_with_confidence=bool(optimum.p_constraint_low >= 1.0 - p_risk),
        feasible_cells=feasible_cells,
        n_feasible=n_feasible,
        n_cells=int(mean_rop.size),
        paired_difference=paired,
        paired_decisive=paired_decisive,
        difference=float(difference),
        difference_low=float(low),
        difference_high=float(high),
        resolution=float(resolution),
        decision=decisions.decision(difference, low, high, resolution),
    )


# ------------------------------------------------------------------------- paper table


def _comparison_row(result: str, quantity: str, unit: str, paper: float, ours: float) -> dict:
    return {
        "result": result,
        "quantity": quantity,
        "unit": unit,
        "paper": paper,
        "ours": ours,
        "difference": ours - paper,
    }


def _point_rows(result: str, ours_v0: float, ours_omega: float) -> list[dict]:
    paper = PAPER_RESULTS[result]
    return [
        _comparison_row(result, "V0", "m h-1", paper["V0"] / M_PER_H, ours_v0 / M_PER_H),
        _comparison_row(result, "Omega", "rpm", paper["Omega"] / RPM, ours_omega / RPM),
    ]


def compare_with_paper(
    det: DeterministicOptimum, robust: RobustOptimum, eff: DeterministicOptimum
) -> list[dict[str, Any]]:
    """Table of our optima against :data:`PAPER_RESULTS`, in m/h, rpm and %.

    Units are spelled as in the NetCDF files (CF/UDUNITS): ``m h-1``, ``rpm``, ``%``.

    Parameters
    ----------
    det : DeterministicOptimum
        Deterministic rop optimum (``objective="rop"``).
    robust : RobustOptimum
        Robust optimum.
    eff : DeterministicOptimum
        Efficiency optimum (``objective="efficiency"``).

    Returns
    -------
    list of dict
        One row per compared number, keys :data:`COMPARISON_FIELDS`
        (``difference`` = ours − paper); ready for :class:`csv.DictWriter`.
    """
    if det.objective != "rop":
        raise ValueError(f"det: must be a rop optimum, got objective {det.objective!r}")
    if eff.objective != "efficiency":
        raise ValueError(f"eff: must be an efficiency optimum, got objective {eff.objective!r}")
    paper = PAPER_RESULTS
    efficiency_row = _comparison_row(
        "efficiency_optimum",
        "efficiency",
        "%",
        100.0 * paper["efficiency_optimum"]["value"],
        100.0 * eff.value,
    )
    rop_row = _comparison_row(
        "deterministic_rop_optimum",
        "rop",
        "m h-1",
        paper["deterministic_rop_optimum"]["value"] / M_PER_H,
        det.value / M_PER_H,
    )
    mean_rop_row = _comparison_row(
        "robust_rop_optimum",
        "E[ROP]",
        "m h-1",
        paper["robust_rop_optimum"]["value"] / M_PER_H,
        robust.optimum.mean_rop_m_per_h,
    )
    return [
        *_point_rows("efficiency_optimum", eff.V0, eff.Omega),
        efficiency_row,
        *_point_rows("deterministic_rop_optimum", det.V0, det.Omega),
        rop_row,
        *_point_rows("robust_rop_optimum", robust.optimum.V0, robust.optimum.Omega),
        mean_rop_row,
    ]

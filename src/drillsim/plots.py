"""Figures of the drillsim study (matplotlib, Agg backend).

Contour maps in the style of the paper's Figs. 3–6 over the operating window, with V0 in
m/h on the horizontal axis and Ω in rpm on the vertical one; time histories of one cell;
Monte Carlo convergence curves. Data come in SI (the maps and cell files of
:mod:`drillsim.study`) and are converted here, at the edge: m/h, rpm, MPa, kN, %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .study import Cell, StudyPlan, window_map  # noqa: E402
from .units import M_PER_H, RPM  # noqa: E402


@dataclass(frozen=True)
class PlotOptions:
    """The ``plots`` config section.

    Attributes
    ----------
    dpi : int
        Resolution of the PNG files.
    colormap : str
        Matplotlib colormap of the maps.
    levels : int
        Number of filled contour levels.
    time_history_cell : str or tuple of float
        ``"deterministic_optimum"`` or (V0 m/h, Ω rpm) of a simulated cell.
    """

    dpi: int = 150
    colormap: str = "viridis"
    levels: int = 12
    time_history_cell: Any = "deterministic_optimum"

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None) -> "PlotOptions":
        section = dict(section or {})
        choice = section.get("time_history_cell", cls.time_history_cell)
        if not isinstance(choice, str):
            choice = tuple(float(v) for v in choice)
        return cls(dpi=int(section.get("dpi", cls.dpi)),
                   colormap=str(section.get("colormap", cls.colormap)),
                   levels=int(section.get("levels", cls.levels)),
                   time_history_cell=choice)


def _save(figure, path: str, options: PlotOptions) -> None:
    import os
    import uuid
    from pathlib import Path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.stem}.{uuid.uuid4().hex}{path.suffix}")
    try:
        figure.savefig(temporary, dpi=options.dpi, bbox_inches="tight")
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
        plt.close(figure)


def _axes_values(ds) -> tuple[np.ndarray, np.ndarray]:
    return ds["V0"].values / M_PER_H, ds["Omega"].values / RPM


def draw_map(ax, ds, values: np.ndarray, options: PlotOptions, label: str,
             vmin: float | None = None, vmax: float | None = None):
    """Filled contours of ``values`` (dims V0, Omega of ``ds``) with the grid points.

    Falls back to a cell plot (pcolormesh) when a window has a single value on an axis or
    too few finite values to contour.

    Returns
    -------
    matplotlib mappable (for a colour bar)
    """
    v0, omega = _axes_values(ds)
    values = np.ma.masked_invalid(np.asarray(values, dtype=float))
    grid_v0, grid_omega = np.meshgrid(v0, omega, indexing="ij")
    finite = values.compressed()
    if finite.size and vmin is None:
        vmin = float(finite.min())
    if finite.size and vmax is None:
        vmax = float(finite.max())
    if vmin is not None and vmax is not None and vmax <= vmin:
        vmax = vmin + max(abs(vmin) * 1e-6, 1e-12)
    contourable = v0.size >= 2 and omega.size >= 2 and finite.size >= 3
    if contourable:
        levels = np.linspace(vmin, vmax, options.levels + 1)
        mappable = ax.contourf(grid_v0, grid_omega, values, levels=levels,
                               cmap=options.colormap, extend="neither")
    else:
        mappable = ax.pcolormesh(grid_v0, grid_omega, values, cmap=options.colormap,
                                 vmin=vmin, vmax=vmax, shading="nearest")
    ax.plot(grid_v0.ravel(), grid_omega.ravel(), ".", color="0.3", markersize=3, clip_on=False,
            zorder=4)
    colorbar = ax.figure.colorbar(mappable, ax=ax, format="%.4g")
    colorbar.set_label(label)
    ax.set_xlabel("V0 (m/h)")
    ax.set_ylabel("Ω (rpm)")
    return mappable


def _mark(ax, entry: Mapping[str, Any] | None, label: str, color: str = "red",
          marker: str = "x", size: float = 12) -> None:
    if entry:
        style = {"markerfacecolor": "none"} if marker == "o" else {}
        ax.plot([entry["V0_m_per_h"]], [entry["Omega_rpm"]], marker, color=color,
                markersize=size, markeredgewidth=3, label=label, clip_on=False, zorder=5,
                **style)
        ax.legend(loc="upper left", fontsize=8, framealpha=0.8)


def _mark_failed(ax, ds, failed: np.ndarray) -> None:
    if np.any(failed):
        v0, omega = _axes_values(ds)
        i, j = np.nonzero(failed)
        ax.plot(v0[i], omega[j], "s", markerfacecolor="none", markeredgecolor="black",
                markersize=9, label="failed run", clip_on=False, zorder=5)


def _optimum(optima: Mapping[str, Any], name: str) -> Mapping[str, Any] | None:
    entry = optima.get(name) or {}
    if not entry.get("feasible"):
        return None
    return entry["optimum"] if name == "robust_rop_optimum" else entry


def map_figures(deterministic, statistics, optima: Mapping[str, Any], plan: StudyPlan,
                options: PlotOptions, outputs: Mapping[str, str]) -> None:
    """Write the map figures.

    Parameters
    ----------
    deterministic : xarray.Dataset
        ``results/maps/deterministic.nc`` (union of the grids).
    statistics : xarray.Dataset
        ``results/maps/statistics.nc``.
    optima : mapping
        Contents of ``results/optima.json``.
    plan : StudyPlan
    options : PlotOptions
    outputs : mapping
        Paths by figure name: ``efficiency``, ``stress_margin``, ``rop``, ``mean_rop``,
        ``p_constraint``, ``optima``.
    """
    efficiency = window_map(deterministic, plan.efficiency_window.cells)
    rop = window_map(deterministic, plan.rop_window.cells)
    det_opt = _optimum(optima, "deterministic_rop_optimum")
    eff_opt = _optimum(optima, "efficiency_optimum")
    rob_opt = _optimum(optima, "robust_rop_optimum")

    figure, ax = plt.subplots(figsize=(6, 4.5))
    draw_map(ax, efficiency, 100.0 * efficiency["efficiency"].values, options, "efficiency (%)")
    _mark_failed(ax, efficiency, efficiency["status"].values == 1)
    _mark(ax, eff_opt, "efficiency optimum")
    ax.set_title("Drilling efficiency, nominal parameters")
    _save(figure, outputs["efficiency"], options)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    margin = rop["stress_margin"].values / 1e6
    draw_map(ax, rop, margin, options, "UTS − max σ_VM (MPa)")
    infeasible = np.isfinite(margin) & (margin < 0)
    if infeasible.any() and rop.sizes["V0"] >= 2 and rop.sizes["Omega"] >= 2:
        v0, omega = _axes_values(rop)
        grid_v0, grid_omega = np.meshgrid(v0, omega, indexing="ij")
        ax.contourf(grid_v0, grid_omega, np.where(np.isfinite(margin), margin, np.nan),
                    levels=[np.nanmin(margin) - 1.0, 0.0], colors="none", hatches=["///"])
        ax.contour(grid_v0, grid_omega, margin, levels=[0.0], colors="black", linewidths=1.5)
    _mark_failed(ax, rop, rop["status"].values == 1)
    ax.set_title(f"Stress margin (UTS = {plan.uts / 1e6:.0f} MPa); hatched: UTS exceeded")
    _save(figure, outputs["stress_margin"], options)

    rop_values = rop["rop"].values / M_PER_H
    mean_rop = statistics["mean_rop"].transpose("V0", "Omega").values / M_PER_H
    both = np.concatenate([rop_values[np.isfinite(rop_values)], mean_rop[np.isfinite(mean_rop)]])
    common = (float(both.min()), float(both.max())) if both.size else (None, None)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    draw_map(ax, rop, rop_values, options, "rate of penetration (m/h)")
    _mark_failed(ax, rop, rop["status"].values == 1)
    _mark(ax, det_opt, "deterministic optimum")
    ax.set_title("Rate of penetration, nominal parameters")
    _save(figure, outputs["rop"], options)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    draw_map(ax, statistics, mean_rop, options, "E[ROP] (m/h)")
    _mark(ax, rob_opt, "robust optimum", color="orange", marker="o", size=14)
    ax.set_title(f"Expected rate of penetration, {plan.n_realizations} realisations")
    _save(figure, outputs["mean_rop"], options)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    probability = statistics["p_constraint"].transpose("V0", "Omega").values
    draw_map(ax, statistics, probability, options, "P(UTS − max σ_VM ≥ 0)", vmin=0.0, vmax=1.0)
    if statistics.sizes["V0"] >= 2 and statistics.sizes["Omega"] >= 2 and \
            np.nanmin(probability) < 1.0 - plan.p_risk <= np.nanmax(probability):
        v0, omega = _axes_values(statistics)
        ax.contour(*np.meshgrid(v0, omega, indexing="ij"), probability,
                   levels=[1.0 - plan.p_risk], colors="white", linewidths=1.5)
    _mark(ax, rob_opt, "robust optimum", color="orange", marker="o", size=14)
    ax.set_title(f"Probability of meeting the stress limit (P_risk = {plan.p_risk:g})")
    _save(figure, outputs["p_constraint"], options)

    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    draw_map(left, rop, rop_values, options, "rop (m/h)", *common)
    _mark(left, det_opt, "deterministic optimum")
    left.set_title("Deterministic: max rop s.t. UTS − max σ_VM ≥ 0")
    draw_map(right, statistics, mean_rop, options, "E[ROP] (m/h)", *common)
    _mark(right, rob_opt, "robust optimum", color="orange", marker="o", size=14)
    if det_opt:
        _mark(right, det_opt, "deterministic optimum")
    right.set_title(f"Robust: max E[ROP] s.t. P ≥ {1 - plan.p_risk:g}")
    _save(figure, outputs["optima"], options)


def time_history_cell(options: PlotOptions, optima: Mapping[str, Any]) -> Cell:
    """The cell whose time histories are drawn (the deterministic rop optimum by default).

    Raises
    ------
    ValueError
        If the deterministic optimum is asked for but no cell was feasible.
    """
    choice = options.time_history_cell
    if choice == "deterministic_optimum":
        entry = _optimum(optima, "deterministic_rop_optimum")
        if entry is None:
            raise ValueError("plots.time_history_cell: no deterministic optimum (no feasible "
                             "cell); choose a cell [V0 m/h, Omega rpm]")
        return Cell(entry["V0_m_per_h"], entry["Omega_rpm"])
    return Cell(*choice)


def time_history_figure(path: str, cell: Cell, options: PlotOptions, out: str) -> None:
    """Bit velocity, bit speed, bit-rock force and torque of a nominal cell file."""
    import xarray as xr

    with xr.open_dataset(path) as opened:
        ds = opened.isel(realization=0).load()
    time = ds["time"].values
    panels = [
        ("bit_velocity", 1.0 / M_PER_H, "bit velocity (m/h)", cell.V0_m_per_h, "V0"),
        ("bit_speed", 1.0 / RPM, "bit speed (rpm)", cell.Omega_rpm, "Ω"),
        ("bit_force", 1e-3, "bit-rock force (kN)", None, None),
        ("bit_torque", 1e-3, "bit-rock torque (kN m)", None, None),
    ]
    figure = plt.figure(figsize=(12, 9), layout="constrained")
    grid = figure.add_gridspec(len(panels), 2, width_ratios=(2.2, 1.0))
    axes = [figure.add_subplot(grid[0, 0])]
    axes += [figure.add_subplot(grid[k, 0], sharex=axes[0]) for k in range(1, len(panels))]
    _orbit_panels(figure, grid, ds, len(panels))
    for ax, (name, factor, label, reference, reference_label) in zip(axes, panels):
        ax.plot(time, ds[name].values * factor, linewidth=0.8)
        if reference is not None:
            ax.axhline(reference, color="red", linestyle="--", linewidth=0.8,
                       label=f"imposed {reference_label}")
            ax.legend(loc="upper right", fontsize=8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    rop = float(ds["rop"].values) / M_PER_H
    status = "ok" if int(ds["status"].values) == 0 else f"failed: {ds['failure_reason'].values}"
    axes[0].set_title(f"Nominal dynamics at V0 = {cell.V0_label} m/h, Ω = {cell.Omega_label} rpm "
                      f"(rop = {rop:.1f} m/h, {status})")
    _save(figure, out, options)


def _orbit_panels(figure, grid, ds, n_rows: int) -> None:
    """Cross-section orbits (v, w) at the stations, with the borehole wall (gap circle)."""
    if "lateral_v" not in ds:
        return
    gap = float(ds.attrs.get("gap_m", np.nan))
    stations = ds["station_x"].values[:n_rows]
    for k, x in enumerate(stations):
        ax = figure.add_subplot(grid[k, 1])
        v = ds["lateral_v"].values[:, k] * 1e3
        w = ds["lateral_w"].values[:, k] * 1e3
        ax.plot(v, w, linewidth=0.6)
        ax.plot(v[:1], w[:1], "o", color="green", markersize=3, label="start")
        if np.isfinite(gap):
            angle = np.linspace(0.0, 2.0 * np.pi, 200)
            ax.plot(1e3 * gap * np.cos(angle), 1e3 * gap * np.sin(angle), color="black",
                    linewidth=0.8, label="wall (gap)")
        impacts = ds["station_impacts"].values[k] if "station_impacts" in ds else np.nan
        ax.set_title(f"orbit at x = {x:.1f} m ({impacts:.0f} impacts)", fontsize=9)
        ax.set_xlabel("v (mm)", fontsize=8)
        ax.set_ylabel("w (mm)", fontsize=8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(loc="upper right", fontsize=7)


def convergence_figure(dataset, verdicts: Sequence[Mapping[str, Any]], options: PlotOptions,
                       out: str) -> None:
    """conv(N) and the running mean of the ROP with its interval, one panel per cell."""
    n_cells = dataset.sizes["cell"]
    if n_cells == 0:
        figure, ax = plt.subplots(figsize=(7, 3))
        ax.text(0.5, 0.5, "no cell to show: no robust optimum and no study.convergence_cells",
                ha="center", va="center")
        ax.set_axis_off()
        _save(figure, out, options)
        return
    figure, axes = plt.subplots(n_cells, 1, figsize=(7, 3.2 * max(n_cells, 1)), squeeze=False)
    n = dataset["n"].values
    for k, ax in enumerate(axes[:, 0]):
        conv = dataset["conv"].values[k] / M_PER_H
        mean = dataset["running_mean"].values[k] / M_PER_H
        low = dataset["running_mean_low"].values[k] / M_PER_H
        high = dataset["running_mean_high"].values[k] / M_PER_H
        ax.plot(n, conv, "-", label="conv(N)")
        ax.plot(n, mean, "-", label="running mean")
        ax.fill_between(n, low, high, alpha=0.25, label="confidence band")
        verdict = verdicts[k] if k < len(verdicts) else {}
        change = verdict.get("relative_change")
        text = ("converged" if verdict.get("converged") else "not converged")
        if change is not None and not (isinstance(change, float) and math.isnan(change)):
            text += f" (relative change {change:.2%})"
        ax.set_title(f"{dataset['cell_label'].values[k]} [{dataset['role'].values[k]}]: {text}",
                     fontsize=9)
        ax.set_xlabel("number of realisations N")
        ax.set_ylabel("ROP (m/h)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    figure.tight_layout()
    _save(figure, out, options)

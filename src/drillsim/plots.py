"""Figures of the drillsim study (matplotlib, Agg backend).

Contour maps in the style of the paper's Figs. 3–6 over the operating window, with V0 in
m/h on the horizontal axis and Ω in rpm on the vertical one; time histories of one cell;
Monte Carlo convergence curves. Data come in SI (the maps and cell files of
:mod:`drillsim.pipeline`) and are converted here, at the edge: m/h, rpm, MPa, kN, %.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drillsim import quantities
from drillsim.config import config_section, schema_default  # noqa: E402
from drillsim.io.atomic import atomic_output  # noqa: E402
from drillsim.pipeline.aggregation import window_map  # noqa: E402
from drillsim.pipeline.grids import Cell, StudyPlan
from drillsim.units import KN, M_PER_H, MM, MPA, RPM  # noqa: E402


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

    dpi: int = schema_default("plots.dpi")
    colormap: str = schema_default("plots.colormap")
    levels: int = schema_default("plots.levels")
    time_history_cell: Any = schema_default("plots.time_history_cell")

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None) -> PlotOptions:
        """Build from the ``plots`` section (schema-checked, defaults filled in)."""
        section = config_section({"plots": section}, "plots")
        choice = section["time_history_cell"]
        if not isinstance(choice, str):
            choice = tuple(float(v) for v in choice)
        return cls(
            dpi=int(section["dpi"]),
            colormap=str(section["colormap"]),
            levels=int(section["levels"]),
            time_history_cell=choice,
        )


def _save(figure, path: str, options: PlotOptions, note: str | None = None) -> None:
    if note:
        figure.text(0.01, 0.005, note, fontsize=7, color="0.35", ha="left", va="bottom")
    try:
        with atomic_output(path) as temporary:
            figure.savefig(temporary, dpi=options.dpi, bbox_inches="tight")
    finally:
        plt.close(figure)


def window_note(ds) -> str | None:
    """ "observables over [t_start, t_f] s" from a dataset's provenance, None if unknown."""
    start, end = ds.attrs.get("t_start_s"), ds.attrs.get("t_final_s")
    if start is None or end is None:
        return None
    return f"observables over the analysis window [{float(start):g}, {float(end):g}] s"


def _axes_values(ds) -> tuple[np.ndarray, np.ndarray]:
    return ds["V0"].values / M_PER_H, ds["Omega"].values / RPM


def contour_levels(vmin: float, vmax: float, n: int) -> np.ndarray:
    """About ``n`` filled-contour levels at round values covering [vmin, vmax].

    >>> levels = contour_levels(0.3661, 0.8197, 12)
    >>> [round(float(level), 9) for level in levels[:3]], bool(levels[0] <= 0.3661 < 0.8197 <= levels[-1])
    ([0.35, 0.4, 0.45], True)
    """
    from matplotlib.ticker import MaxNLocator

    levels = MaxNLocator(nbins=n, steps=[1, 2, 2.5, 5, 10]).tick_values(vmin, vmax)
    levels = levels[
        (levels >= levels[levels <= vmin].max(initial=levels[0]))
        & (levels <= levels[levels >= vmax].min(initial=levels[-1]))
    ]
    return levels


def _pad_limits(ax, v0: np.ndarray, omega: np.ndarray, fraction: float = 0.06) -> None:
    """Axis limits a little beyond the grid, so that markers at its edges stay whole."""
    for values, setter in ((v0, ax.set_xlim), (omega, ax.set_ylim)):
        lo, hi = float(np.min(values)), float(np.max(values))
        span = hi - lo if hi > lo else max(abs(lo) * 0.2, 1.0)
        setter(lo - fraction * span, hi + fraction * span)


def draw_map(
    ax,
    ds,
    values: np.ndarray,
    options: PlotOptions,
    label: str,
    vmin: float | None = None,
    vmax: float | None = None,
    cells: bool | None = None,
    uncertainty: np.ndarray | float | None = None,
):
    """A map of ``values`` (dims V0, Omega of ``ds``) with the grid points.

    Coarse grids (fewer than :data:`CONTOUR_MIN_POINTS` points on an axis) and discrete
    fields (``cells=True``: probabilities of a few realisations) are drawn as cells, one
    per simulated point with its edges visible, since contours would interpolate between
    a handful of values; finer grids as filled contours at round levels
    (:func:`contour_levels`). The axes reach a little beyond the grid (grey outside the
    window) so that the markers of optima at its corners are drawn whole. With
    ``uncertainty`` (the half-width of each value's interval, or one for all), a map whose
    whole range lies within it is labelled "flat within uncertainty".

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
    if cells is None:
        cells = min(v0.size, omega.size) < CONTOUR_MIN_POINTS
    if contourable and not cells:
        levels = contour_levels(vmin, vmax, options.levels)
        mappable = ax.contourf(
            grid_v0, grid_omega, values, levels=levels, cmap=options.colormap, extend="neither"
        )
    else:
        mappable = ax.pcolormesh(
            grid_v0,
            grid_omega,
            values,
            cmap=options.colormap,
            vmin=vmin,
            vmax=vmax,
            shading="nearest",
            edgecolors="0.6",
            linewidth=0.5,
        )
    ax.plot(
        grid_v0.ravel(),
        grid_omega.ravel(),
        ".",
        color="0.3",
        markersize=3,
        zorder=4,
        label="grid point (simulated cell)",
    )
    ax.set_facecolor("0.9")
    _pad_limits(ax, v0, omega)
    if uncertainty is not None and finite.size:
        spread = np.nanmax(np.broadcast_to(np.asarray(uncertainty, dtype=float), values.shape))
        if np.isfinite(spread) and finite.max() - finite.min() <= 2.0 * spread:
            ax.text(
                0.5,
                0.5,
                f"flat within uncertainty\n(range {finite.max() - finite.min():.3g} ≤ ±{spread:.3g})",
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=10,
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.5"},
                zorder=6,
            )
    colorbar = ax.figure.colorbar(mappable, ax=ax)
    colorbar.set_label(label)
    ax.set_xlabel("V0 (m/h)")
    ax.set_ylabel("Ω (rpm)")
    return mappable


#: Fewest grid points on each axis for a map drawn as contours (else as cells).
CONTOUR_MIN_POINTS = 5


def _legend_below(ax) -> None:
    """The legend under the axes (off the data)."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize=8, frameon=False)


def _mark(
    ax,
    entry: Mapping[str, Any] | None,
    label: str,
    color: str = "red",
    marker: str = "x",
    size: float = 12,
) -> None:
    if entry:
        style = {"markerfacecolor": "none"} if marker == "o" else {}
        ax.plot(
            [entry["V0_m_per_h"]],
            [entry["Omega_rpm"]],
            marker,
            color=color,
            markersize=size,
            markeredgewidth=3,
            label=label,
            zorder=5,
            **style,
        )
    _legend_below(ax)


def _mark_failed(ax, ds, failed: np.ndarray) -> None:
    if np.any(failed):
        v0, omega = _axes_values(ds)
        i, j = np.nonzero(failed)
        ax.plot(
            v0[i],
            omega[j],
            "s",
            markerfacecolor="none",
            markeredgecolor="black",
            markersize=9,
            label="failed run",
            zorder=5,
        )
        _legend_below(ax)


def _optimum(optima: Mapping[str, Any], name: str) -> Mapping[str, Any] | None:
    entry = optima.get(name) or {}
    if not entry.get("feasible"):
        return None
    return entry["optimum"] if name == "robust_rop_optimum" else entry


def map_figures(
    deterministic,
    statistics,
    optima: Mapping[str, Any],
    plan: StudyPlan,
    options: PlotOptions,
    outputs: Mapping[str, str],
) -> None:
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
    note = window_note(deterministic)
    det_opt = _optimum(optima, "deterministic_rop_optimum")
    eff_opt = _optimum(optima, "efficiency_optimum")
    rob_opt = _optimum(optima, "robust_rop_optimum")

    figure, ax = plt.subplots(figsize=(6, 4.5))
    draw_map(ax, efficiency, 100.0 * efficiency["efficiency"].values, options, "efficiency (%)")
    _mark_failed(ax, efficiency, efficiency["status"].values == 1)
    _mark(ax, eff_opt, "efficiency optimum")
    ax.set_title("Drilling efficiency, nominal parameters")
    _save(figure, outputs["efficiency"], options, note)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    margin = rop["stress_margin"].values / MPA
    # Its uncertainty: the Monte Carlo half-width of the mean stress at each cell.
    half = _half_width(statistics, "max_von_mises", MPA)
    draw_map(ax, rop, margin, options, "UTS − max σ_VM (MPa)", uncertainty=half)
    infeasible = np.isfinite(margin) & (margin < 0)
    if infeasible.any() and rop.sizes["V0"] >= 2 and rop.sizes["Omega"] >= 2:
        v0, omega = _axes_values(rop)
        grid_v0, grid_omega = np.meshgrid(v0, omega, indexing="ij")
        ax.contourf(
            grid_v0,
            grid_omega,
            np.where(np.isfinite(margin), margin, np.nan),
            levels=[np.nanmin(margin) - 1.0, 0.0],
            colors="none",
            hatches=["///"],
        )
        ax.contour(grid_v0, grid_omega, margin, levels=[0.0], colors="black", linewidths=1.5)
    _mark_failed(ax, rop, rop["status"].values == 1)
    ax.set_title(f"Stress margin (UTS = {plan.uts / MPA:.0f} MPa); hatched: UTS exceeded")
    _save(figure, outputs["stress_margin"], options, note)

    rop_values = rop["rop"].values / M_PER_H
    mean_rop = statistics["mean_rop"].transpose("V0", "Omega").values / M_PER_H
    both = np.concatenate([rop_values[np.isfinite(rop_values)], mean_rop[np.isfinite(mean_rop)]])
    common = (float(both.min()), float(both.max())) if both.size else (None, None)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    draw_map(ax, rop, rop_values, options, "rate of penetration (m/h)")
    _mark_failed(ax, rop, rop["status"].values == 1)
    _mark(ax, det_opt, "deterministic optimum")
    ax.set_title("Rate of penetration, nominal parameters")
    _save(figure, outputs["rop"], options, note)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    draw_map(ax, statistics, mean_rop, options, "E[ROP] (m/h)")
    _mark(ax, rob_opt, "robust optimum", color="orange", marker="o", size=14)
    ax.set_title(
        f"Expected rate of penetration E[ROP], {plan.n_realizations} realisations per cell"
    )
    _save(figure, outputs["mean_rop"], options, note)

    figure, ax = plt.subplots(figsize=(6, 4.5))
    probability = statistics["p_constraint"].transpose("V0", "Omega").values
    draw_map(ax, statistics, probability, options, "P(UTS − max σ_VM ≥ 0)", 0.0, 1.0, cells=True)
    if (
        statistics.sizes["V0"] >= 2
        and statistics.sizes["Omega"] >= 2
        and np.nanmin(probability) < 1.0 - plan.p_risk <= np.nanmax(probability)
    ):
        v0, omega = _axes_values(statistics)
        ax.contour(
            *np.meshgrid(v0, omega, indexing="ij"),
            probability,
            levels=[1.0 - plan.p_risk],
            colors="white",
            linewidths=1.5,
        )
    _mark(ax, rob_opt, "robust optimum", color="orange", marker="o", size=14)
    ax.set_title(f"Probability of meeting the stress limit (P_risk = {plan.p_risk:g})")
    _save(figure, outputs["p_constraint"], options, note)

    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    draw_map(left, rop, rop_values, options, "rop (m/h)", *common)
    _mark(left, det_opt, "deterministic optimum")
    left.set_title("Deterministic: max rop s.t. UTS − max σ_VM ≥ 0")
    draw_map(right, statistics, mean_rop, options, "E[ROP] (m/h)", *common)
    _mark(right, rob_opt, "robust optimum", color="orange", marker="o", size=14)
    if det_opt:
        _mark(right, det_opt, "deterministic optimum")
    right.set_title(f"Robust: max E[ROP] s.t. P ≥ {1 - plan.p_risk:g}")
    _save(figure, outputs["optima"], options, note)


def _half_width(statistics, name: str, factor: float):
    """Half-width of the Monte Carlo interval on the mean of ``name`` per cell (display
    unit), or None when the statistics do not have it."""
    if f"mean_{name}_low" not in statistics:
        return None
    low = statistics[f"mean_{name}_low"].transpose("V0", "Omega").values
    high = statistics[f"mean_{name}_high"].transpose("V0", "Omega").values
    return 0.5 * (high - low) / factor


_INDEX_TITLES = {
    "stick_slip_severity": "stick-slip severity (ω_max − ω_min)/2Ω",
    "stuck_fraction": "fraction of time stuck",
    "off_rock_fraction": "bit-bounce fraction (off the rock)",
    "lateral_velocity_rms": "lateral vibration level (RMS lateral speed)",
    "mechanical_specific_energy": "mechanical specific energy (Teale)",
}


def drilling_index_figure(statistics, optima: Mapping[str, Any], options: PlotOptions,
                          out: str) -> None:  # fmt: skip
    """Maps of the Monte Carlo means of the drilling indices over the rop grid (issue 20):
    stick-slip severity, fraction of time stuck, bit-bounce fraction, lateral vibration
    level and mechanical specific energy, each labelled flat where its range lies within
    its own Monte Carlo half-width."""
    names = [n for n in quantities.DRILLING_INDICES if f"mean_{n}" in statistics]
    figure, axes = plt.subplots(2, 3, figsize=(15, 8.5), layout="constrained")
    rob_opt = _optimum(optima, "robust_rop_optimum")
    for ax, name in zip(axes.ravel(), names):
        q = quantities.BY_NAME[name]
        factor = q.factor if q.display else 1.0
        values = statistics[f"mean_{name}"].transpose("V0", "Omega").values / factor
        label = f"{name.replace('_', ' ')}" + (f" ({q.display})" if q.display else "")
        draw_map(ax, statistics, values, options, label,
                 uncertainty=_half_width(statistics, name, factor))  # fmt: skip
        _mark(ax, rob_opt, "robust optimum", color="orange", marker="o", size=12)
        ax.set_title(_INDEX_TITLES.get(name, name), fontsize=9)
    for ax in axes.ravel()[len(names) :]:
        ax.set_axis_off()
    figure.suptitle("Drilling indices: Monte Carlo means per cell")
    _save(figure, out, options, window_note(statistics))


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
            raise ValueError(
                "plots.time_history_cell: no deterministic optimum (no feasible "
                "cell); choose a cell [V0 m/h, Omega rpm]"
            )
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
        ("bit_force", 1.0 / KN, "bit-rock force (kN)", None, None),
        ("bit_torque", 1.0 / KN, "bit-rock torque (kN m)", None, None),
    ]
    figure = plt.figure(figsize=(12, 9), layout="constrained")
    grid = figure.add_gridspec(len(panels), 2, width_ratios=(2.2, 1.0))
    axes = [figure.add_subplot(grid[0, 0])]
    axes += [figure.add_subplot(grid[k, 0], sharex=axes[0]) for k in range(1, len(panels))]
    _orbit_panels(figure, grid, ds, len(panels))
    for ax, (name, factor, label, reference, reference_label) in zip(axes, panels):
        ax.plot(time, ds[name].values * factor, linewidth=0.8)
        if reference is not None:  # the key in a small title, off the data
            ax.axhline(reference, color="red", linestyle="--", linewidth=0.8)
            unit = "m/h" if reference_label == "V0" else "rpm"
            ax.set_title(
                f"red dashed: imposed {reference_label} = {reference:g} {unit}",
                fontsize=8,
                loc="right",
            )
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    start = float(ds.attrs.get("t_start_s", 0.0))
    if start > 0.0:
        for ax in axes:
            ax.axvspan(time[0], start, color="0.9", zorder=0)
        axes[0].text(
            start,
            1.0,
            " analysis window →",
            transform=axes[0].get_xaxis_transform(),
            fontsize=8,
            va="bottom",
        )
    rop = float(ds["rop"].values) / M_PER_H
    status = "ok" if int(ds["status"].values) == 0 else f"failed: {ds['failure_reason'].values}"
    figure.suptitle(
        f"Nominal dynamics at V0 = {cell.V0_m_per_h:g} m/h, "
        f"Ω = {cell.Omega_rpm:g} rpm (rop = {rop:.3g} m/h, {status})"
    )
    _save(figure, out, options, window_note(ds))


def _orbit_panels(figure, grid, ds, n_rows: int) -> None:
    """Cross-section orbits (v, w) at the stations, with the borehole wall (gap circle)."""
    if "lateral_v" not in ds:
        return
    gap = float(ds.attrs.get("gap_m", np.nan))
    stations = ds["station_x"].values[:n_rows]
    for k, x in enumerate(stations):
        ax = figure.add_subplot(grid[k, 1])
        v = ds["lateral_v"].values[:, k] / MM
        w = ds["lateral_w"].values[:, k] / MM
        ax.plot(v, w, linewidth=0.6)
        ax.plot(v[:1], w[:1], "o", color="green", markersize=3, label="start")
        if np.isfinite(gap):
            angle = np.linspace(0.0, 2.0 * np.pi, 200)
            ax.plot(
                gap / MM * np.cos(angle),
                gap / MM * np.sin(angle),
                color="black",
                linewidth=0.8,
                label="wall (gap)",
            )
        impacts = ds["station_impacts"].values[k] if "station_impacts" in ds else np.nan
        ax.set_title(f"orbit at x = {x:.1f} m ({impacts:.0f} impacts)", fontsize=9)
        ax.set_xlabel("v (mm)", fontsize=8)
        ax.set_ylabel("w (mm)", fontsize=8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        if k == 0:  # the key in the title, off the data
            ax.set_title(
                f"orbit at x = {x:.1f} m ({impacts:.0f} impacts)\n"
                "black: wall (gap), green dot: start",
                fontsize=9,
            )


_ROLE_TITLES = {
    "robust_optimum": "Robust optimum",
    "configured": "Configured cell (study.convergence_cells)",
}


def convergence_figure(
    dataset, verdicts: Sequence[Mapping[str, Any]], options: PlotOptions, out: str
) -> None:
    """Monte Carlo convergence, one row per cell.

    Left: the running mean of the ROP with its confidence band (level from the
    dataset's ``confidence``). Right: conv(N) relative to its final value, in %, with the
    tolerance band over the last half of N that the verdict checks. (conv(N) itself is
    within a fraction of a per cent of the running mean when the spread is small, so the
    two are not drawn on one axis.)
    """
    n_cells = dataset.sizes["cell"]
    if n_cells == 0:
        figure, ax = plt.subplots(figsize=(7, 3))
        ax.text(
            0.5,
            0.5,
            "no cell to show: no robust optimum and no study.convergence_cells",
            ha="center",
            va="center",
        )
        ax.set_axis_off()
        _save(figure, out, options)
        return
    confidence = float(dataset.attrs.get("confidence", 0.95))
    figure, axes = plt.subplots(n_cells, 2, figsize=(11, 3.6 * n_cells), squeeze=False)
    n = dataset["n"].values
    for k in range(n_cells):
        left, right = axes[k]
        conv = dataset["conv"].values[k] / M_PER_H
        mean = dataset["running_mean"].values[k] / M_PER_H
        low = dataset["running_mean_low"].values[k] / M_PER_H
        high = dataset["running_mean_high"].values[k] / M_PER_H
        left.fill_between(
            n,
            low,
            high,
            alpha=0.25,
            color="C0",
            linewidth=0,
            label=f"{100 * confidence:g} % confidence band of the mean (Student t)",
        )
        left.plot(n, mean, "-o", color="C0", markersize=3, label="running mean of ROP")
        left.set_xlabel("number of realisations N")
        left.set_ylabel("ROP (m/h)")
        left.grid(alpha=0.3)
        left.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8, frameon=False)

        verdict = verdicts[k] if k < len(verdicts) else {}
        tolerance = float(verdict.get("rel_tol") or dataset.attrs.get("rel_tol", 0.01))
        finite = np.isfinite(conv)
        if finite.any():
            final = conv[finite][-1]
            count = int(finite.sum())
            relative = 100.0 * (conv / final - 1.0)
            start = (count + 1) // 2
            right.axvspan(
                start - 0.5,
                count + 0.5,
                color="0.9",
                zorder=0,
                label="last half of N (checked by the verdict)",
            )
            right.fill_between(
                [start - 0.5, count + 0.5],
                -100 * tolerance,
                100 * tolerance,
                color="C2",
                alpha=0.25,
                linewidth=0,
                label=f"±{100 * tolerance:g} % tolerance",
            )
            right.plot(
                n,
                relative,
                "-s",
                color="C1",
                markersize=3,
                label="conv(N) = √(mean of ROP²) relative to conv(n)",
            )
            right.axhline(0.0, color="0.4", linewidth=0.8)
        from matplotlib.ticker import MaxNLocator

        for ax in (left, right):
            ax.set_xlim(0.5, max(int(np.isfinite(conv).sum()), 1) + 0.5)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        right.set_xlabel("number of realisations N")
        right.set_ylabel("conv(N) / conv(n) − 1 (%)")
        right.grid(alpha=0.3)
        right.legend(
            loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8, frameon=False, ncol=2
        )

        change = verdict.get("relative_change")
        text = "converged" if verdict.get("converged") else "not converged"
        if change is not None and not (isinstance(change, float) and math.isnan(change)):
            text += (
                f" (largest change of conv(N) over the last half {_percent(change)} "
                f"{'≤' if verdict.get('converged') else '>'} {100 * tolerance:g} %)"
            )
        role = str(dataset["role"].values[k])
        v0 = float(dataset["cell_V0_m_per_h"].values[k])
        omega = float(dataset["cell_Omega_rpm"].values[k])
        left.set_title(
            f"{_ROLE_TITLES.get(role, role)}, V0 = {v0:g} m/h, Ω = {omega:g} rpm: {text}",
            fontsize=9,
            loc="left",
        )
    figure.tight_layout()
    _save(figure, out, options)


#: Colours of the parameters in the sensitivity figure (colour-blind safe, Okabe-Ito).
PARAMETER_COLOURS = {"alpha": "#0072B2", "gamma": "#E69F00", "mu": "#009E73"}
_NOT_FITTED_COLOUR = "0.85"


def _sensitivity_cell(dataset, optima: Mapping[str, Any]) -> tuple[int, int, str]:
    """Grid indices of the cell whose indices are drawn as bars, and its role."""
    robust = _optimum(optima, "robust_rop_optimum")
    v0, omega = dataset["V0"].values, dataset["Omega"].values
    if robust is not None:
        i = int(np.argmin(np.abs(v0 - robust["V0_m_per_h"] * M_PER_H)))
        j = int(np.argmin(np.abs(omega - robust["Omega_rpm"] * RPM)))
        return i, j, "robust optimum"
    return v0.size - 1, omega.size - 1, "corner cell"


def sensitivity_figure(dataset, optima: Mapping[str, Any], options: PlotOptions, out: str) -> None:
    """Dominant parameter per cell (top) and the indices at the robust optimum (bottom).

    Parameters
    ----------
    dataset : xarray.Dataset
        ``results/maps/sensitivity.nc`` (:func:`drillsim.analysis.sensitivity.sensitivity_map`).
    optima : mapping
        ``results/optima.json`` (the bars are drawn at the robust optimum).
    options : PlotOptions
    out : str
        PNG path.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from drillsim.analysis.sensitivity import OBSERVABLE_NAMES, PARAMETER_SYMBOLS

    parameters = [str(p) for p in dataset["parameter"].values]
    observables = [str(o) for o in dataset["observable"].values]
    v0, omega = _axes_values(dataset)
    colours = ListedColormap([_NOT_FITTED_COLOUR] + [PARAMETER_COLOURS[p] for p in parameters])
    bar_i, bar_j, role = _sensitivity_cell(dataset, optima)
    figure, axes = plt.subplots(
        2,
        len(observables),
        figsize=(4.2 * len(observables), 7.6),
        squeeze=False,
        gridspec_kw={"height_ratios": [1.15, 1.0]},
    )
    for k, name in enumerate(observables):
        ax = axes[0, k]
        dominant = dataset["dominant_parameter"].values[k].astype(float)
        ax.pcolormesh(
            *_cell_edges(v0, omega),
            (dominant + 1).T,
            cmap=colours,
            vmin=-0.5,
            vmax=len(parameters) + 0.5,
            shading="flat",
            edgecolors="white",
            linewidth=1.5,
        )
        total = dataset["total_order"].values[k]
        status = dataset["fit_status"].values[k]
        for i in range(v0.size):
            for j in range(omega.size):
                d = int(dataset["dominant_parameter"].values[k, i, j])
                text = (
                    "n/a"
                    if d < 0
                    else f"{PARAMETER_SYMBOLS[parameters[d]]}\nST {total[i, j, d]:.2f}"
                    + ("\npoor fit" if status[i, j] == 1 else "")
                )
                ax.text(
                    v0[i],
                    omega[j],
                    text,
                    ha="center",
                    va="center",
                    fontsize=7.5,
                    color="black" if d < 0 else "white",
                    fontweight="bold",
                )
        ax.set_title(f"{OBSERVABLE_NAMES[name]}: dominant parameter", fontsize=10)
        ax.set_xlabel("V0 (m/h)")
        if k == 0:
            ax.set_ylabel("Ω (rpm)")
        ax.set_xticks(v0)
        ax.set_yticks(omega)
        ax.tick_params(labelsize=8)

        ax = axes[1, k]
        first = dataset["first_order"].values[k, bar_i, bar_j]
        total = dataset["total_order"].values[k, bar_i, bar_j]
        positions = np.arange(len(parameters))
        if np.all(np.isfinite(total)):
            ax.bar(
                positions - 0.18,
                first,
                0.36,
                color=[PARAMETER_COLOURS[p] for p in parameters],
                label="first order S",
            )
            ax.bar(
                positions + 0.18,
                total,
                0.36,
                facecolor="white",
                edgecolor=[PARAMETER_COLOURS[p] for p in parameters],
                hatch="///",
                linewidth=1.2,
                label="total ST",
            )
            loo = float(dataset["loo_error"].values[k, bar_i, bar_j])
            degree = int(dataset["degree"].values[k, bar_i, bar_j])
            ax.set_title(
                f"LOO error {_percent(loo)}, degree {degree}, "
                f"{int(dataset['n_samples'].values[k, bar_i, bar_j])} samples"
                + ("\ninteractions not resolved (degree 1: S = ST)" if degree == 1 else ""),
                fontsize=9,
            )
        else:
            reason = str(dataset["fit_reason"].values[k, bar_i, bar_j])
            ax.text(
                0.5,
                0.5,
                "\n".join(_wrap(reason, 38)),
                ha="center",
                va="center",
                fontsize=8,
                transform=ax.transAxes,
            )
            ax.set_title("no expansion", fontsize=9)
        ax.set_xticks(positions, [PARAMETER_SYMBOLS[p] for p in parameters])
        ax.set_ylim(0.0, 1.05)
        ax.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0])
        ax.grid(axis="y", alpha=0.3)
        if k == 0:
            ax.set_ylabel(
                f"Sobol' index at the {role}\n(V0 = {v0[bar_i]:g} m/h, Ω = {omega[bar_j]:g} rpm)",
                fontsize=9,
            )
    handles = [
        Patch(color=PARAMETER_COLOURS[p], label=f"{PARAMETER_SYMBOLS[p]} dominant")
        for p in parameters
    ] + [
        Patch(color=_NOT_FITTED_COLOUR, label="not fitted"),
        Patch(facecolor="0.4", label="first order S (bars)"),
        Patch(facecolor="white", edgecolor="0.4", hatch="///", label="total ST (bars)"),
    ]
    figure.legend(
        handles=handles,
        loc="lower center",
        ncol=len(handles),
        fontsize=8,
        frameon=False,
        bbox_to_anchor=(0.5, 0.0),
    )
    dispersions = ", ".join(
        f"{PARAMETER_SYMBOLS[p]} {100 * dataset.attrs[f'dispersion_{p}']:g} %"
        for p in parameters
        if f"dispersion_{p}" in dataset.attrs
    )
    figure.suptitle(
        "Which random bit-rock parameter drives the spread: Sobol' indices from "
        "a polynomial chaos expansion on the realisations\n"
        f"dispersions {dispersions}; "
        f"{int(dataset.attrs.get('n_realizations', 0))} realisations per cell",
        fontsize=10,
    )
    figure.tight_layout(rect=(0, 0.05, 1, 1))
    _save(figure, out, options)


def _cell_edges(v0: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell edges (midpoints between grid values) for a flat pcolormesh."""

    def edges(values):
        if values.size == 1:
            half = max(abs(values[0]) * 0.05, 0.5)
            return np.array([values[0] - half, values[0] + half])
        middle = (values[1:] + values[:-1]) / 2
        return np.concatenate([[2 * values[0] - middle[0]], middle, [2 * values[-1] - middle[-1]]])

    return np.meshgrid(edges(v0), edges(omega), indexing="xy")


def _wrap(text: str, width: int) -> list[str]:
    import textwrap

    return textwrap.wrap(text, width) or [""]


def _percent(value: float) -> str:
    """A fraction as a percentage with two significant digits (``0.034 %``, ``12 %``)."""
    if not math.isfinite(value):
        return "n/a"
    return f"{float(f'{100 * value:.2g}'):g} %"

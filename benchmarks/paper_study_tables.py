"""Tables of a finished study's maps beside the paper's Figs. 3-6 (docs/reproduction.md).

Run after `snakemake --cores 2 all --configfile config/paper_coarse.yaml` (or
``config/paper_grids.yaml``):

    python benchmarks/paper_study_tables.py results/paper_coarse [--update-docs]
    python benchmarks/paper_study_tables.py results/paper_grids --max-columns 15 --update-docs

prints (and with --update-docs writes into docs/reproduction.md between the study's
markers, ``<!-- paper_coarse:begin -->`` ... ``<!-- paper_coarse:end -->``) the efficiency,
rop, stress-margin, E[ROP] and P(constraint) maps per cell — a grid wider than
``--max-columns`` (:data:`MAX_COLUMNS`) values of V0 as its range and extreme cells instead,
the whole map being the study's figures and ``maps/*.nc`` —, the paper's points one by one
with our intervals (their statistical and numerical parts, ``maps/intervals.nc``) and the
optima against the paper's, and copies the study's figures to ``docs/figures/<study>/``.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
import xarray as xr

from drillsim.analysis.paper import PAPER_RESULTS
from drillsim.io.atomic import write_text_atomic
from drillsim.units import M_PER_H, MPA, RPM

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reproduction.md"
#: A map with more values of V0 than this is summarised (range, extreme cells), not tabled.
MAX_COLUMNS = 6
#: The study's figures that stand beside the paper's Figs. 3-6, and its time histories.
FIGURE_NAMES = (
    "efficiency.png",
    "stress_margin.png",
    "rop.png",
    "mean_rop.png",
    "p_constraint.png",
    "time_histories.png",
)


def replace_block(text: str, body: str, study: str) -> str:
    """``text`` with the part between the study's markers replaced by ``body``."""
    begin, end = f"<!-- {study}:begin -->", f"<!-- {study}:end -->"
    if begin not in text or end not in text:
        raise SystemExit(f"docs/reproduction.md: markers {begin} ... {end} missing")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n{body}\n{end}{tail}"


def grid_summary(values: xr.DataArray, scale: float, fmt: str, cells) -> str:
    """One line for a map too wide to table: its range over the cells and where."""
    found = []
    for v0, omega in cells:
        value = values.sel(V0=v0 * M_PER_H, Omega=omega * RPM, method="nearest").item()
        if np.isfinite(value):
            found.append((value / scale, v0, omega))
    if not found:
        return "no finite value"
    low, high = min(found), max(found)
    v0s, omegas = {c[0] for c in cells}, {c[1] for c in cells}
    return (
        f"{len(v0s)} × {len(omegas)} cells ({len(found)} finite): from "
        f"{format(low[0], fmt)} at ({low[1]:g}, {low[2]:g}) to {format(high[0], fmt)} at "
        f"({high[1]:g}, {high[2]:g}) (V0 m/h, Ω rpm)."
    )


def grid_table(
    values: xr.DataArray, scale: float, fmt: str, cells, max_columns: int = MAX_COLUMNS
) -> str:
    """Markdown table of a map over the cells of one window (rows Ω, columns V0), or its
    summary when it has more than ``max_columns`` values of V0."""
    v0s = sorted({c[0] for c in cells})
    omegas = sorted({c[1] for c in cells})
    if len(v0s) > max_columns:
        return grid_summary(values, scale, fmt, cells)
    head = "| Ω (rpm) \\ V0 (m/h) | " + " | ".join(f"{v:g}" for v in v0s) + " |"
    lines = [head, "|---" * (len(v0s) + 1) + "|"]
    for omega in omegas:
        row = []
        for v0 in v0s:
            value = values.sel(V0=v0 * M_PER_H, Omega=omega * RPM, method="nearest").item()
            row.append(format(value / scale, fmt) if np.isfinite(value) else "–")
        lines.append(f"| {omega:g} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def window_cells(ds: xr.Dataset, window: str) -> list[tuple[float, float]]:
    flag = ds[f"in_{window}_window"].values if f"in_{window}_window" in ds else None
    cells = []
    for i, v0 in enumerate(ds["V0"].values):
        for j, omega in enumerate(ds["Omega"].values):
            if flag is None or flag[i, j]:
                cells.append((round(v0 / M_PER_H, 3), round(omega / RPM, 3)))
    return cells


#: The paper's deterministic objectives tabled at its points: label, display scale, format.
NOMINAL_ROWS = {
    "efficiency": ("efficiency, nominal (%)", 0.01, ".2f"),
    "rop": ("rop, nominal (m/h)", M_PER_H, ".3f"),
}


def at(ds: xr.Dataset, name: str, v0: float, omega: float) -> float:
    """``ds[name]`` at the cell nearest (v0 m/h, omega rpm) (NaN: not simulated there)."""
    return float(ds[name].sel(V0=v0 * M_PER_H, Omega=omega * RPM, method="nearest"))


def paper_points(results: Path) -> str:
    """The paper's optima, one by one: its value against ours at the same cell, with our
    interval's statistical and numerical parts (``maps/intervals.nc``)."""
    deterministic = xr.load_dataset(results / "maps" / "deterministic.nc")
    intervals = xr.load_dataset(results / "maps" / "intervals.nc")
    error = intervals.attrs.get("numerical_error", "")
    method = {1: "collocation", 2: "Monte Carlo", 0: "none"}
    rows = [
        "| paper's point | quantity | paper | ours | statistical ± (95 %) | numerical ± |",
        "|---|---|---|---|---|---|",
    ]
    for result, paper in PAPER_RESULTS.items():
        v0, omega = paper["V0"] / M_PER_H, paper["Omega"] / RPM
        point = f"({v0:g}, {omega:g}) {result.replace('_', ' ')}"
        if paper["objective"] in NOMINAL_ROWS:
            name = paper["objective"]
            label, scale, fmt = NOMINAL_ROWS[name]
            value = at(deterministic, name, v0, omega)
            # The verification's relative error (intervals.nc: of the means) at this value.
            relative = at(intervals, f"mean_{name}_numerical", v0, omega) / max(
                at(intervals, f"mean_{name}", v0, omega), 1e-300
            )
            rows.append(
                f"| {point} | {label} | {paper['value'] / scale:g} | "
                f"{format(value / scale, fmt)} | – | {relative * value / scale:.2g} |"
            )
        else:
            value = at(intervals, "mean_rop", v0, omega)
            how = method.get(int(at(intervals, "statistics_method", v0, omega)), "?")
            rows.append(
                f"| {point} | E[ROP] (m/h; {how}) | {paper['value'] / M_PER_H:g} | "
                f"{value / M_PER_H:.3f} | "
                f"{at(intervals, 'mean_rop_mc_half_width', v0, omega) / M_PER_H:.2g} | "
                f"{at(intervals, 'mean_rop_numerical', v0, omega) / M_PER_H:.2g} |"
            )
        low = at(intervals, "stress_margin_low_total", v0, omega)
        high = at(intervals, "stress_margin_high_total", v0, omega)
        rows.append(
            f"| {point} | UTS − E[max σ_VM] (MPa), total interval | > 0 | "
            f"[{low / MPA:.1f}, {high / MPA:.1f}] | "
            f"{at(intervals, 'stress_margin_mc_half_width', v0, omega) / MPA:.2g} | "
            f"{at(intervals, 'stress_margin_numerical', v0, omega) / MPA:.2g} |"
        )
        rows.append(
            f"| {point} | P(UTS − max σ_VM ≥ 0) | ≥ 0.9 at the robust optimum | "
            f"{at(intervals, 'p_constraint', v0, omega):.4f} | "
            f"[{at(intervals, 'p_constraint_low', v0, omega):.4f}, "
            f"{at(intervals, 'p_constraint_high', v0, omega):.4f}] | included |"
        )
    rows.append("")
    rows.append(f"Numerical error (relative, from the verification): {error}")
    return "\n".join(rows)


def tables(results: Path, max_columns: int = MAX_COLUMNS) -> str:
    deterministic = xr.load_dataset(results / "maps" / "deterministic.nc")
    statistics = xr.load_dataset(results / "maps" / "statistics.nc")
    optima = json.loads((results / "optima.json").read_text())
    uts = optima["settings"]["uts_pa"]
    eff_cells = window_cells(deterministic, "efficiency")
    rop_cells = window_cells(deterministic, "rop")
    stat_cells = [
        (round(v / M_PER_H, 3), round(o / RPM, 3))
        for v in statistics["V0"].values
        for o in statistics["Omega"].values
    ]
    margin = uts - deterministic["max_von_mises"]
    parts = [
        "Efficiency, nominal parameters (%; paper Fig. 3: 2–14 %, optimum (25, 50) ≈ 16 %):",
        "",
        grid_table(deterministic["efficiency"], 0.01, ".1f", eff_cells, max_columns),
        "",
        "Stress margin UTS − max σ_VM, nominal (MPa; paper Fig. 4: 0–500 MPa, violated only "
        "near (10, 70)), over the efficiency window:",
        "",
        grid_table(margin, MPA, ".1f", eff_cells, max_columns),
        "",
        "and over the rop window:",
        "",
        grid_table(margin, MPA, ".1f", rop_cells, max_columns),
        "",
        "Rate of penetration, nominal (m/h; paper Fig. 5: 20–80 m/h, optimum (35, 60) ≈ 90 m/h):",
        "",
        grid_table(deterministic["rop"], M_PER_H, ".2f", rop_cells, max_columns),
        "",
        f"E[ROP] over {int(statistics['n_realizations'].max())} realisations (m/h; paper "
        "Fig. 6: 20–55 m/h, robust optimum (40, 70) ≈ 58 m/h):",
        "",
        grid_table(statistics["mean_rop"], M_PER_H, ".2f", stat_cells, max_columns),
        "",
        "P(UTS − max σ_VM ≥ 0) over the realisations:",
        "",
        grid_table(statistics["p_constraint"], 1.0, ".2f", stat_cells, max_columns),
    ]
    return "\n".join(parts)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", help="the study's home, results/<study>")
    parser.add_argument("--update-docs", action="store_true")
    parser.add_argument("--max-columns", type=int, default=MAX_COLUMNS)
    parser.add_argument("--points", action="store_true", help="the paper's points one by one")
    args = parser.parse_args(argv)
    results = Path(args.results)
    study = results.resolve().name
    text = tables(results, args.max_columns)
    if args.points:
        text = f"{text}\n\nThe paper's points, one by one:\n\n{paper_points(results)}"
    comparison = (results / "comparison.md").read_text().strip()
    comparison = "\n".join(line for line in comparison.splitlines() if not line.startswith("# "))
    comparison = comparison.strip()
    block = f"{text}\n\nOptima against the paper (`results/{study}/comparison.md`):\n\n{comparison}"
    print(block)
    if args.update_docs:
        write_text_atomic(replace_block(DOC.read_text(), block, study), DOC)
        figures = ROOT / "docs" / "figures" / study
        figures.mkdir(parents=True, exist_ok=True)
        for name in FIGURE_NAMES:
            shutil.copyfile(results / "figures" / name, figures / name)
        print(f"updated {DOC} and {figures}")


if __name__ == "__main__":
    main()

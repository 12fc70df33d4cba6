"""A finished study's job times and its wall time projected onto P cores (README, "Cluster").

Reads the Snakemake benchmark files of a study's home (``results/<study>/benchmarks/``:
one per job, its wall time ``s``), gives the job-time distribution per kind (count,
total, median, worst) and projects the study's wall time on P cores by replaying its
DAG with a greedy list schedule: a job starts on the first free core once its inputs exist
(the model, then a cell's nominal run, then its blocks, then its check or Monte Carlo
fall-back, then the aggregation and what follows it, one after the other), each job
costing its measured time plus ``--overhead`` seconds (a SLURM job's two Snakemake
start-ups, ≈ 4 s on an idle node: README, "Cluster"). The projection assumes the P cores
free for the study and as fast as this machine's; a site's queueing comes on top.

``--monte-carlo N`` adds the same study by Monte Carlo with N realisations per rop cell
in blocks of ``--block-size`` (the paper's 128 in 16), each realisation costing what the
cell's own measured blocks cost per run (the collocation blocks integrate the same cell
over the same window), in place of the collocation blocks and checks.

    python benchmarks/study_cost.py results/paper_grids --cores 2 64 512 --monte-carlo 128
"""

from __future__ import annotations

import argparse
import heapq
import re
import statistics
from dataclasses import dataclass
from pathlib import Path

import xarray as xr

#: Post-processing jobs run after the aggregation, in this order (each needs the last).
AFTER_AGGREGATE = ("aggregate", "convergence", "optimize", "plots")


@dataclass(frozen=True)
class Job:
    kind: str  # model | nominal | block | montecarlo | aggregate | convergence | ...
    cell: str | None  # "V0~25.000/Omega~50.000" for a cell's jobs
    seconds: float


def job_times(results: Path) -> list[Job]:
    """Every job of the study that left a benchmark file, with its wall time (s)."""
    jobs = []
    for path in sorted((results / "benchmarks").rglob("*.tsv")):
        rows = path.read_text().strip().splitlines()
        if len(rows) < 2:
            continue
        seconds = float(rows[-1].split("\t")[0])
        relative = path.relative_to(results / "benchmarks")
        if relative.parts[0] == "cells":
            cell = "/".join(relative.parts[1:3])
            kind = re.sub(r"~\d+$", "", path.stem)
        else:
            cell, kind = None, relative.parts[0].removesuffix(".tsv")
        jobs.append(Job(kind, cell, seconds))
    return jobs


def runs_per_cell(results: Path) -> dict[str, int]:
    """Realisations integrated in each cell's block files."""
    counts = {}
    for path in (results / "cells").glob("*/*/block~*.nc"):
        cell = "/".join(path.parts[-3:-1])
        with xr.open_dataset(path) as ds:
            counts[cell] = counts.get(cell, 0) + ds.sizes["realization"]
    return counts


def by_monte_carlo(jobs: list[Job], runs: dict[str, int], n: int, block_size: int) -> list[Job]:
    """The same study with ``n`` Monte Carlo realisations per stochastic cell."""
    per_run = {}
    for cell, count in runs.items():
        per_run[cell] = sum(j.seconds for j in jobs if j.cell == cell and j.kind == "block") / count
    kept = [j for j in jobs if j.kind not in ("block", "montecarlo")]
    for cell, seconds in per_run.items():
        for start in range(0, n, block_size):
            kept.append(Job("block", cell, seconds * min(block_size, n - start)))
    return kept


def project(jobs: list[Job], cores: int, overhead: float = 0.0) -> float:
    """Wall time (s) of the study on ``cores`` cores by a greedy list schedule of its DAG."""
    free = [0.0] * cores
    heapq.heapify(free)

    def run(ready: float, seconds: float) -> float:
        start = max(heapq.heappop(free), ready)
        end = start + seconds + overhead
        heapq.heappush(free, end)
        return end

    model = sum(j.seconds for j in jobs if j.kind == "model")
    t_model = run(0.0, model)
    cells = sorted({j.cell for j in jobs if j.cell is not None})
    # Nominal runs first (Snakemake's greedy order: every ready job, the earliest first),
    # then each cell's blocks once its nominal run is done, then its check.
    nominal_end = {}
    checks = []
    for cell in cells:
        nominal = [j.seconds for j in jobs if j.cell == cell and j.kind == "nominal"]
        nominal_end[cell] = run(t_model, nominal[0]) if nominal else t_model
    last = max(nominal_end.values(), default=t_model)
    block_end = {}
    for cell in sorted(cells, key=nominal_end.get):
        ends = [
            run(nominal_end[cell], j.seconds) for j in jobs if j.cell == cell and j.kind == "block"
        ]
        block_end[cell] = max(ends, default=nominal_end[cell])
    for cell in sorted(cells, key=block_end.get):
        for j in jobs:
            if j.cell == cell and j.kind == "montecarlo":
                checks.append(run(block_end[cell], j.seconds))
    last = max([last, *block_end.values(), *checks])
    for kind in AFTER_AGGREGATE:
        last = last + sum(j.seconds for j in jobs if j.kind == kind) + overhead
    return last


def distribution(jobs: list[Job]) -> list[tuple[str, int, float, float, float]]:
    """(kind, count, total s, median s, worst s) per kind of job."""
    rows = []
    for kind in sorted({j.kind for j in jobs}):
        seconds = [j.seconds for j in jobs if j.kind == kind]
        rows.append((kind, len(seconds), sum(seconds), statistics.median(seconds), max(seconds)))
    return rows


def hours(seconds: float) -> str:
    if seconds >= 3600:
        return f"{seconds / 3600:.2f} h"
    return f"{seconds / 60:.1f} min"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="the study's home, results/<study>")
    parser.add_argument("--cores", type=int, nargs="+", default=[2, 64, 512])
    parser.add_argument("--overhead", type=float, default=4.0, help="s per job on a cluster")
    parser.add_argument("--monte-carlo", type=int, default=0, metavar="N")
    parser.add_argument("--block-size", type=int, default=16)
    args = parser.parse_args(argv)
    jobs = job_times(args.results)
    print("| job | count | total | median | worst |\n|---|---|---|---|---|")
    for kind, count, total, median, worst in distribution(jobs):
        print(f"| {kind} | {count} | {total:.0f} s | {median:.1f} s | {worst:.1f} s |")
    total = sum(j.seconds for j in jobs)
    print(f"\n{len(jobs)} jobs, {total:.0f} core-s ({total / 3600:.2f} core-hours)\n")
    studies = [("as run", jobs)]
    if args.monte_carlo:
        mc = by_monte_carlo(jobs, runs_per_cell(args.results), args.monte_carlo, args.block_size)
        studies.append((f"Monte Carlo {args.monte_carlo}", mc))
    head = " | ".join(f"{p} cores" for p in args.cores)
    print(f"| study | core-hours | {head} |\n|---|---|" + "---|" * len(args.cores))
    for name, study in studies:
        walls = []
        for p in args.cores:
            overhead = 0.0 if p <= 2 else args.overhead
            walls.append(hours(project(study, p, overhead)))
        core_hours = sum(j.seconds for j in study) / 3600
        print(f"| {name} ({len(study)} jobs) | {core_hours:.2f} | " + " | ".join(walls) + " |")
    print(
        "\n(a cluster core taken as fast as this machine's; "
        f"{args.overhead:g} s per job on more than 2 cores)"
    )


if __name__ == "__main__":
    main()

"""Benchmark: the `aggregate` job on the paper-size study (issue 12: its resources).

Writes synthetic cell files laid out as config/paper.yaml's study (317 nominal files with
10 s of time series at 200 Hz, 1144 blocks of 16 realisations), made from one real nominal
run and one real block of a 40-element model (their variables, attributes and sizes, with
each file's V0, Omega and realisations set), then times in a fresh process what the
aggregate job does: the check of every cell file (drillsim.pipeline.aggregation.check_cell_files) and
the three maps. Reports wall times and the process's peak RSS.

Usage::

    python benchmarks/bench_aggregate.py [--config config/paper.yaml] [--json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def load_config(path: Path) -> dict:
    """config/config.yaml overlaid by ``path`` and validated, as the pipeline reads them."""
    from drillsim.config import load_config, validate_config

    return validate_config(load_config(REPO / "config" / "config.yaml", path))


def write_cells(root: Path, config: dict) -> int:
    """Synthetic cell files of the study of ``config`` under ``root``; returns their count."""

    from drillsim.config import ModelParameters
    from drillsim.io.atomic import write_dataset_atomic
    from drillsim.model.build import build_model
    from drillsim.pipeline import grids
    from drillsim.uq.montecarlo import run_cell

    plan = grids.StudyPlan.from_config(config)
    model = build_model(
        ModelParameters.from_dict({"n_elements": 40, "reduced_basis": {"n_modes": 12}})
    )
    short = {
        **config,
        "simulation": {
            **config["simulation"],
            "t_final": 0.01,
            "time_step": 2.0e-4,
            "output_stride": 10,
        },
    }
    n_time = (
        int(
            round(
                config["simulation"]["t_final"]
                / config["simulation"]["time_step"]
                / config["simulation"].get("output_stride", 25)
            )
        )
        + 1
    )
    nominal = run_cell(model, short, 0.01, 6.0)
    # Stretch the time series to the configured window (the file size of a real run).
    times = np.linspace(0.0, config["simulation"]["t_final"], n_time)
    stretched = {}
    for name, variable in nominal.data_vars.items():
        if "time" in variable.dims:
            shape = tuple(n_time if d == "time" else nominal.sizes[d] for d in variable.dims)
            stretched[name] = (variable.dims, np.resize(variable.values, shape), variable.attrs)
    nominal = nominal.drop_dims("time").assign_coords(time=("time", times)).assign(stretched)
    block = run_cell(model, short, 0.01, 6.0, realizations=range(plan.block_size))
    count = 0
    for cell in plan.nominal_cells:
        ds = nominal.assign_coords(V0=cell.V0, Omega=cell.Omega)
        write_dataset_atomic(ds, root / grids.nominal_path(cell))
        count += 1
    for cell in plan.stochastic_cells:
        for k in range(plan.n_blocks):
            indices = plan.block_realizations(k)
            ds = block.isel(realization=slice(0, len(indices))).assign_coords(
                V0=cell.V0, Omega=cell.Omega, realization=np.arange(indices.start, indices.stop)
            )
            ds.attrs["realization_range"] = f"{indices.start}:{indices.stop}"
            write_dataset_atomic(ds, root / grids.block_path(cell, k))
            count += 1
    return count


AGGREGATE = r"""
import json, os, resource, sys, time
import yaml
from drillsim.pipeline import aggregation, grids
config = json.loads(sys.argv[1])
os.chdir(sys.argv[2])
plan = grids.StudyPlan.from_config(config)
timings = {}
t = time.perf_counter(); problems = aggregation.check_cell_files(plan)
timings["check_s"] = time.perf_counter() - t
assert not problems, problems[:3]
nominal = {cell: grids.nominal_path(cell) for cell in plan.nominal_cells}
t = time.perf_counter()
det = aggregation.deterministic_map(nominal, plan.efficiency_window.cells, plan.rop_window.cells, plan.uts)
timings["deterministic_s"] = time.perf_counter() - t
blocks = [grids.block_path(c, k) for c in plan.stochastic_cells for k in range(plan.n_blocks)]
t = time.perf_counter(); sto = aggregation.stochastic_map(blocks); timings["stochastic_s"] = time.perf_counter() - t
t = time.perf_counter(); stats = aggregation.statistics_map(sto, plan.uts, plan.confidence)
timings["statistics_s"] = time.perf_counter() - t
timings["max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
timings["stochastic_sizes"] = dict(sto.sizes)
print(json.dumps(timings))
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config/paper.yaml")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    config = load_config(REPO / args.config)
    with tempfile.TemporaryDirectory(prefix="bench-aggregate-") as tmp:
        started = time.perf_counter()
        count = write_cells(Path(tmp), config)
        written = time.perf_counter() - started
        size_mb = sum(p.stat().st_size for p in Path(tmp).rglob("*.nc")) / 1e6
        started = time.perf_counter()
        out = subprocess.run(
            [sys.executable, "-c", AGGREGATE, json.dumps(config), tmp],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        total = time.perf_counter() - started
    results = {
        "files": count,
        "size_mb": size_mb,
        "write_s": written,
        "process_s": total,
        **json.loads(out),
    }
    if args.json:
        print(json.dumps(results, indent=1))
        return 0
    print(
        f"{args.config}: {count} synthetic cell files, {size_mb:.0f} MB (written in "
        f"{written:.0f} s)"
    )
    print(f"check of every cell file  {results['check_s']:7.1f} s")
    print(f"deterministic map         {results['deterministic_s']:7.1f} s")
    print(
        f"stochastic map            {results['stochastic_s']:7.1f} s  {results['stochastic_sizes']}"
    )
    print(f"statistics map            {results['statistics_s']:7.1f} s")
    print(f"whole process             {total:7.1f} s, peak RSS {results['max_rss_mb']:.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

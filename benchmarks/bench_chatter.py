"""The chattering run of issue 29 against its quiet sibling, with and without the contact
updates.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_chatter.py [--repeats 1]

The reproducer: the default study's verification level ``basis~2`` at its convergence cell
(the default config's physics with 98 modes + every axial and torsional mode below 320 Hz
+ 4 corrections = 127 vectors, the default step tolerance 3e-6), the pipe resting on the
wall, (25 m/h, 57.5 rpm), the nominal bit-rock law, observables over the cell's window
[4, 6] s (Hann-weighted). Rebuilding the tangent at every change of the contact set
(``simulation.tangent_update_rank: 0``, main 7e895eb's rule), the lift-off nodes go in and
out of contact step after step: ≈ 53 000 steps and ≈ 104 000 rebuilds, and a spurious
lateral regime (RMS lateral speed 5.8 mm/s against 6 µm/s, wall force 324 kN against
86 kN) that made the verification's basis check a comparison with a wrong reference. With
the contact updates (rank 32) the same run is quiet. Its quiet sibling: the default basis
(67 vectors), which never chattered.

Prints per case the wall time (the median of ``--repeats``), steps, rebuilds, updates,
iterations and the observables, and the ratio of each case's wall time to the quiet
sibling's (issue 29's target: ≤ 2). One process, one thread, cases one after another.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings, load_config
from drillsim.dynamics.simulate import simulate, warm_up
from drillsim.model.build import build_model

REPO = Path(__file__).resolve().parents[1]
V0, OMEGA = 25.0 / 3600.0, 57.5 * 2.0 * np.pi / 60.0  # m/s, rad/s
DOUBLED = {"n_modes": 98, "axial_torsional_cutoff_hz": 320.0}  # the basis~2 level
CASES = (  # (name, basis overrides, tangent_update_rank)
    ("quiet sibling: 67 vectors", {}, 32),
    ("127 vectors, contact updates", DOUBLED, 32),
    ("127 vectors, rebuild at every change", DOUBLED, 0),
)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args(argv)
    config = load_config(REPO / "config" / "config.yaml")
    warm_up()
    models = {}
    rows = []
    for name, basis, rank in CASES:
        key = tuple(sorted(basis.items()))
        if key not in models:
            section = dict(config["model"])
            section["reduced_basis"] = {**section["reduced_basis"], **basis}
            models[key] = build_model(ModelParameters.from_dict(section))
        model = models[key]
        settings = SimulationSettings.from_dict(
            {
                **config["simulation"],
                "window": "fixed",
                "window_weight": "hann",
                "t_start": 4.0,
                "t_final": 6.0,
                "tangent_update_rank": rank,
            }
        )
        walls = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            result = simulate(model, V0, OMEGA, settings, progress=False)
            walls.append(time.perf_counter() - start)
        rows.append((name, model.basis.vectors.shape[1], statistics.median(walls), result))
    quiet = rows[0][2]
    print(f"(25 m/h, 57.5 rpm), nominal law, window [4, 6] s; {os.cpu_count()} CPUs, "
          f"load average {np.round(os.getloadavg(), 2).tolist()}")  # fmt: skip
    print("| case | vectors | wall (s) | / quiet | steps | rebuilds | updates | iterations "
          "| efficiency | max σ_VM (MPa) | RMS lateral speed (m/s) | max wall force (kN) |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, vectors, wall, r in rows:
        c = r.step_counts
        print(
            f"| {name} | {vectors} | {wall:.1f} | {wall / quiet:.2f} | {int(c['n_steps'][0])} "
            f"| {int(c['n_tangents'][0])} | {int(c['n_tangent_updates'][0])} "
            f"| {int(c['n_iterations'][0])} | {float(r.efficiency[0]):.6f} "
            f"| {float(r.max_von_mises[0]) / 1e6:.4f} | {float(r.lateral_velocity_rms[0]):.3g} "
            f"| {float(r.max_wall_force[0]) / 1e3:.1f} |"
        )


if __name__ == "__main__":
    main()

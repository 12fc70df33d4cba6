"""The chattering realisation of issue 29 against its quiet sibling, with and without the
contact updates.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_chatter.py [--tf 4] [--ranks 32 0]

The reproducer: the default config's physics with main 7e895eb's basis and step tolerance
(98 modes + every axial and torsional mode below 320 Hz + 4 corrections = 127 vectors,
tolerance 2.5e-8), the pipe resting on the wall, (25 m/h, 57.5 rpm), realisations 5 (quiet)
and 6 (at 7e895eb: 57 605 steps and 64 504 tangent rebuilds against 22 754 and 223 for
realisation 5, the lift-off node going in and out of contact step after step), window
[2, tf] s. For each ``simulation.tangent_update_rank`` (32: the contact updates followed at
every iterate; 0: a rebuild at every change of the contact set, as 7e895eb) it prints per
realisation the wall time, steps, rebuilds, updates, rejections at contact changes and the
observables, and the ratio of realisation 6's wall time to realisation 5's (issue 29's
target: ≤ 2). One realisation per ``simulate`` call, one process, one thread.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings, load_config
from drillsim.dynamics.simulate import simulate, warm_up
from drillsim.model.build import build_model
from drillsim.uq.laws import UncertaintyStudy, sample_realisations

REPO = Path(__file__).resolve().parents[1]
V0, OMEGA = 25.0 / 3600.0, 57.5 * 2.0 * np.pi / 60.0  # m/s, rad/s
QUIET, CHATTERING = 5, 6


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tf", type=float, default=4.0, help="end of the run, s (window from 2 s)")
    parser.add_argument("--ranks", type=int, nargs="+", default=[32, 0])
    args = parser.parse_args(argv)
    config = load_config(REPO / "config" / "config.yaml")
    model_section = dict(config["model"])
    model_section["reduced_basis"] = {
        **model_section["reduced_basis"],
        "n_modes": 98,
        "axial_torsional_cutoff_hz": 320.0,
    }
    model = build_model(ModelParameters.from_dict(model_section))
    study = UncertaintyStudy.from_config(config["uncertainty"])
    draws = sample_realisations(study.laws, [QUIET, CHATTERING], study.seed, study.design)
    warm_up()
    print(f"{model.basis.vectors.shape[1]} basis vectors, window [2, {args.tf}] s")
    print("| rank | realisation | wall (s) | steps | rebuilds | updates | rejected at a contact "
          "change | efficiency | max σ_VM (MPa) |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for rank in args.ranks:
        settings = SimulationSettings.from_dict(
            {
                **config["simulation"],
                "window": "fixed",
                "window_weight": "uniform",
                "t_start": 2.0,
                "t_final": args.tf,
                "step_tolerance": 2.5e-8,
                "tangent_update_rank": rank,
            }
        )
        walls = {}
        for k, index in enumerate((QUIET, CHATTERING)):
            start = time.perf_counter()
            result = simulate(
                model,
                V0,
                OMEGA,
                settings,
                alpha=draws["alpha"][k : k + 1],
                gamma=draws["gamma"][k : k + 1],
                mu=draws["mu"][k : k + 1],
                progress=False,
            )
            walls[index] = time.perf_counter() - start
            counts = result.step_counts
            print(
                f"| {rank} | {index} | {walls[index]:.1f} | {int(counts['n_steps'][0])} "
                f"| {int(counts['n_tangents'][0])} | {int(counts['n_tangent_updates'][0])} "
                f"| {int(counts['rejected_contact'][0])} | {float(result.efficiency[0]):.6f} "
                f"| {float(result.max_von_mises[0]) / 1e6:.4f} |"
            )
        print(f"rank {rank}: realisation {CHATTERING} / {QUIET} wall time "
              f"{walls[CHATTERING] / walls[QUIET]:.2f}")  # fmt: skip
    print(f"load average {np.round(os.getloadavg(), 2).tolist()}")


if __name__ == "__main__":
    main()

"""When does each cell of a study reach a stationary window? The stopping rule, cell by cell.

Issue 28: over the default study's [2, 4] s window the efficiency at (40 m/h, 70 rpm) is
0.320, over [4, 8] s 0.248: the first torsional mode's limit cycle grows slowly where the
bit's negative damping is weak. This script runs the nominal law at every cell of a
config's grids with the sliding window (``simulation.window: stationary``; its
``window_length`` and ``t_final`` as the cap, overridable) and prints, per cell, the window
the stopping rule chose, whether it is stationary, the last changes of rop, efficiency and
max σ_VM between successive windows, the observables and the wall time. ``--model`` and
``--simulation`` override keys of those sections (JSON), e.g. a cheaper step tolerance.

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_stationarity.py config/config.yaml \
        [--length 2] [--cap 16] [--simulation '{"step_tolerance": 1e-7}'] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import time

from drillsim.config import ModelParameters, SimulationSettings, load_config
from drillsim.config.accuracy import AccuracyRule
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.pipeline.grids import StudyPlan
from drillsim.units import M_PER_H, MPA


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="+")
    parser.add_argument("--length", type=float, help="window_length, s")
    parser.add_argument("--cap", type=float, help="t_final, s")
    parser.add_argument("--weight", choices=["uniform", "hann"], help="window_weight")
    parser.add_argument("--model", default="{}", help="JSON overrides of the model section")
    parser.add_argument("--simulation", default="{}", help="JSON overrides of simulation")
    parser.add_argument("--cells", default=None, help="JSON list of [V0 m/h, Omega rpm]")
    parser.add_argument("--json", default=None, help="write the rows here")
    args = parser.parse_args()
    config = load_config(*args.config)
    model_section = {**config.get("model", {}), **json.loads(args.model)}
    simulation = {
        **config.get("simulation", {}),
        **json.loads(args.simulation),
        "window": "stationary",
    }
    if args.length:
        simulation["window_length"] = args.length
    if args.cap:
        simulation["t_final"] = args.cap
    if args.weight:
        simulation["window_weight"] = args.weight
    settings = SimulationSettings.from_dict(simulation)
    accuracy = AccuracyRule.from_config(config)
    if args.cells:
        cells = [tuple(c) for c in json.loads(args.cells)]
    else:
        plan = StudyPlan.from_config(config)
        cells = sorted({(c.V0_m_per_h, c.Omega_rpm) for c in plan.nominal_cells})
    model = build_model(ModelParameters.from_dict(model_section))
    rows = []
    print(
        "| V0 (m/h) | Omega (rpm) | window (s) | stationary | d rop (m/h) | d efficiency "
        "| d max σ_VM (MPa) | rop (m/h) | efficiency | max σ_VM (MPa) | wall (s) |"
    )
    print("|" + "---|" * 11)
    for v0, omega in cells:
        started = time.perf_counter()
        result = simulate(model, v0 * M_PER_H, omega * 2 * 3.141592653589793 / 60, settings,
                          progress=False, accuracy=accuracy)  # fmt: skip
        wall = time.perf_counter() - started
        row = {
            "V0_m_per_h": v0,
            "Omega_rpm": omega,
            "window": [float(result.window_start[0]), float(result.t_reached[0])],
            "stationary": float(result.stationary[0]),
            "change_rop_m_per_h": float(result.segment_change_rop[0] / M_PER_H),
            "change_efficiency": float(result.segment_change_efficiency[0]),
            "change_max_von_mises_mpa": float(result.segment_change_max_von_mises[0] / MPA),
            "rop_m_per_h": float(result.rop[0] / M_PER_H),
            "efficiency": float(result.efficiency[0]),
            "max_von_mises_mpa": float(result.max_von_mises[0] / MPA),
            "status": int(result.status[0]),
            "n_steps": int(result.n_steps),
            "wall_s": wall,
        }
        rows.append(row)
        print(
            f"| {v0:g} | {omega:g} | [{row['window'][0]:g}, {row['window'][1]:g}] "
            f"| {'yes' if row['stationary'] == 1 else 'no'} | {row['change_rop_m_per_h']:+.3g} "
            f"| {row['change_efficiency']:+.3g} | {row['change_max_von_mises_mpa']:+.3g} "
            f"| {row['rop_m_per_h']:.4f} | {row['efficiency']:.4f} "
            f"| {row['max_von_mises_mpa']:.3f} | {wall:.0f} |",
            flush=True,
        )
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(rows, handle, indent=1)


if __name__ == "__main__":
    main()

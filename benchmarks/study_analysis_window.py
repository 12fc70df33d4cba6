"""How long the start-up transient lasts: rop and efficiency over successive sub-windows.

Issue 18: over the default 2 s window rop was 24 % below V0 at 10 m/h. The string starts
moving rigidly with the drive and shortens elastically while the bit load builds up, by
≈ ½(F_drive + |F_BR|)L/(EA) ≈ 1.5 mm, which takes longer the slower the drive. This script
runs the corners and the centre of the rop window for ``--tf`` seconds and prints, for
each sub-window of ``--width`` seconds, rop/V0 and the efficiency computed from the 200 Hz
time series (trapezoid of the bit and drive powers), so that t_start can be chosen where
both have settled.

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_analysis_window.py [--tf 4] [--width 0.5]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, RPM

POINTS = [(10, 45), (10, 70), (40, 45), (40, 70), (25, 57.5)]  # (m/h, rpm)


def case(args):
    point, tf, width = args
    model = build_model(ModelParameters())
    settings = SimulationSettings(t_final=tf, output_stride=5)
    V0, Omega = point[0] * M_PER_H, point[1] * RPM
    result = simulate(model, V0, Omega, settings, progress=False)
    t = result.times
    s = {k: v[0] for k, v in result.series.items()}
    rate = np.maximum(s["bit_velocity"], 0.0)
    p_out = rate * np.maximum(-s["bit_force"], 0.0) + np.maximum(s["bit_speed"], 0.0) * np.maximum(
        -s["bit_torque"], 0.0
    )
    p_in = V0 * np.maximum(s["drive_force"], 0.0) + Omega * np.maximum(s["drive_torque"], 0.0)
    rows = []
    edges = np.arange(0.0, tf + 1e-9, width)
    for a, b in zip(edges[:-1], edges[1:]):
        keep = (t >= a - 1e-9) & (t <= b + 1e-9)
        rows.append(
            {
                "window": [float(a), float(b)],
                "rop_over_V0": float(np.trapezoid(rate[keep], t[keep]) / (b - a) / V0),
                "efficiency": float(
                    np.trapezoid(p_out[keep], t[keep]) / np.trapezoid(p_in[keep], t[keep])
                ),
            }
        )
    return {"point": point, "rows": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tf", type=float, default=4.0)
    parser.add_argument("--width", type=float, default=0.5)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json")
    args = parser.parse_args()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(case, [(p, args.tf, args.width) for p in POINTS]))
    for r in results:
        print(f"V0 = {r['point'][0]} m/h, Omega = {r['point'][1]} rpm")
        for row in r["rows"]:
            a, b = row["window"]
            print(
                f"  [{a:4.2f}, {b:4.2f}] s  rop/V0 {row['rop_over_V0']:.4f}  eff {row['efficiency']:.4f}"
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()

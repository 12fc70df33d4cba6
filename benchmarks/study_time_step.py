"""Time-step convergence study: observables of 1 s runs against Δt (docs/model.md).

Runs the model (500 elements, the default basis; ``--paper-basis``: the paper's 49 modes
without static corrections, as for the numbers in docs/model.md) at the corners and
centre of the rate-of-penetration window for several Δt and prints, for each Δt, the
largest relative change of rop, efficiency and max von Mises stress when Δt is halved.

    python benchmarks/study_time_step.py [--tf 1.0] [--dts 4e-4 2e-4 1e-4 5e-5] [--paper-basis]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, RPM

POINTS = [(10, 45), (10, 70), (40, 45), (40, 70), (20, 60)]  # (m/h, rpm)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tf", type=float, default=1.0)
    parser.add_argument("--dts", type=float, nargs="+", default=[4e-4, 2e-4, 1e-4, 5e-5])
    parser.add_argument(
        "--paper-basis", action="store_true", help="49 modes without static corrections"
    )
    args = parser.parse_args()
    overrides = {"reduced_basis": {"static_corrections": []}} if args.paper_basis else {}
    model = build_model(ModelParameters.from_dict(overrides))
    rows = []
    for v0, rpm in POINTS:
        for dt in args.dts:
            settings = SimulationSettings(t_final=args.tf, time_step=dt, output_stride=10**6)
            r = simulate(model, v0 * M_PER_H, rpm * RPM, settings, progress=False)
            row = dict(
                V0_m_per_h=v0,
                Omega_rpm=rpm,
                dt=dt,
                rop_m_per_h=float(r.rop_m_per_h[0]),
                efficiency=float(r.efficiency[0]),
                max_von_mises_MPa=float(r.max_von_mises[0] / 1e6),
                iterations_per_step=r.n_iterations / r.n_steps,
                rejected=r.n_rejected,
                status=int(r.status[0]),
                wall_s=round(r.wall_time, 2),
            )
            rows.append(row)
            print(json.dumps(row), flush=True)
    print("\nlargest relative change when dt is halved (over the points):")
    for coarse, fine in zip(args.dts[:-1], args.dts[1:]):
        worst = {}
        for v0, rpm in POINTS:
            a = next(
                r for r in rows if (r["V0_m_per_h"], r["Omega_rpm"], r["dt"]) == (v0, rpm, coarse)
            )
            b = next(
                r for r in rows if (r["V0_m_per_h"], r["Omega_rpm"], r["dt"]) == (v0, rpm, fine)
            )
            for key in ("rop_m_per_h", "efficiency", "max_von_mises_MPa"):
                change = abs(a[key] - b[key]) / abs(b[key])
                worst[key] = max(worst.get(key, 0.0), change)
        print(
            f"  dt {coarse:.1e} -> {fine:.1e}: "
            + ", ".join(f"{k} {v:.2e}" for k, v in worst.items())
        )


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()

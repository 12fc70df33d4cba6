"""Reduced-basis convergence of the torsional dynamics, with and without stiffness damping.

Issue 18: with the paper's mass-proportional damping alone the efficiency moves by ±6 % and
the largest bit speed by ±25 % when the basis grows. Every torsional mode of the
fixed-free string has the same value φ(L)² = 2/(ρJL) at the bit, so the velocity-weakening
bit torque (slope −∂T_BR/∂ω = μ_BR |F_BR| R_bh ξ'(ω) < 0 beyond 1.40 rad/s) gives every
torsional mode the same negative damping, and c[M] gives them all the same positive c:
their linear growth rates are equal, whatever their frequency. This script runs the
operating point with several bases and several stiffness-proportional dampings β and
prints rop, efficiency, max σ_VM, the largest bit speed and the dominant frequency of the
bit speed over the second half of the window.

    OPENBLAS_NUM_THREADS=1 python benchmarks/study_basis_damping.py [--tf 2] \
        [--point 35 60] [--betas 0 4e-4] [--workers 2] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, MPA, RPM

CORRECTIONS = ["bit_force", "bit_torque", "uniform_axial", "uniform_torque"]
BASES = {
    "49+4 (default)": {"n_modes": 49, "static_corrections": CORRECTIONS},
    "49 (paper)": {"n_modes": 49, "static_corrections": []},
    "120+4": {"n_modes": 120, "static_corrections": CORRECTIONS},
    "<80 Hz+4": {"cutoff_hz": 80.0, "static_corrections": CORRECTIONS},
    "<200 Hz+4": {"cutoff_hz": 200.0, "static_corrections": CORRECTIONS},
    "49+AT<80 Hz+4": {
        "n_modes": 49,
        "axial_torsional_cutoff_hz": 80.0,
        "static_corrections": CORRECTIONS,
    },
    "49+AT<160 Hz+4": {
        "n_modes": 49,
        "axial_torsional_cutoff_hz": 160.0,
        "static_corrections": CORRECTIONS,
    },
    "70+4": {"n_modes": 70, "static_corrections": CORRECTIONS},
    "100+4": {"n_modes": 100, "static_corrections": CORRECTIONS},
    "<40 Hz+4": {"cutoff_hz": 40.0, "static_corrections": CORRECTIONS},
}


def dominant_frequency(times, signal, start):
    """Frequency (Hz) of the largest peak of the spectrum of ``signal`` over t ≥ start."""
    keep = times >= start
    x = signal[keep] - np.mean(signal[keep])
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    freqs = np.fft.rfftfreq(x.size, times[1] - times[0])
    return float(freqs[1 + np.argmax(spectrum[1:])])


def case(args):
    label, basis, beta, point, tf, n_elements = args
    params = ModelParameters.from_dict(
        {"n_elements": n_elements, "damping_stiffness": beta, "reduced_basis": basis}
    )
    model = build_model(params)
    settings = SimulationSettings(t_final=tf, output_stride=5)
    result = simulate(model, point[0] * M_PER_H, point[1] * RPM, settings, progress=False)
    speed = result.series["bit_speed"][0]
    return {
        "basis": label,
        "beta": beta,
        "size": int(model.basis.size),
        "status": int(result.status[0]),
        "rop_m_per_h": float(result.rop_m_per_h[0]),
        "efficiency": float(result.efficiency[0]),
        "max_von_mises_MPa": float(result.max_von_mises[0] / MPA),
        "max_bit_speed": float(np.nanmax(speed)),
        "min_bit_speed": float(np.nanmin(speed[result.times >= tf / 2])),
        "dominant_hz": dominant_frequency(result.times, speed, tf / 2),
        "steps_per_s": result.n_steps / tf,
        "wall_s": result.wall_time,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tf", type=float, default=2.0)
    parser.add_argument("--point", type=float, nargs=2, default=[35.0, 60.0], help="m/h rpm")
    parser.add_argument("--betas", type=float, nargs="+", default=[0.0, 4e-4])
    parser.add_argument("--bases", nargs="+", default=list(BASES))
    parser.add_argument("--n-elements", type=int, default=500)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", help="write the rows to this file")
    args = parser.parse_args()
    cases = [
        (label, BASES[label], beta, args.point, args.tf, args.n_elements)
        for beta in args.betas
        for label in args.bases
    ]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(case, cases))
    print(
        f"{'basis':>16} {'beta s':>8} {'m':>4} {'rop m/h':>9} {'eff':>7} {'sVM MPa':>8} "
        f"{'max w':>6} {'min w':>6} {'f Hz':>6} {'steps/s':>8}"
    )
    for r in rows:
        print(
            f"{r['basis']:>16} {r['beta']:8.1e} {r['size']:4d} {r['rop_m_per_h']:9.4f} "
            f"{r['efficiency']:7.4f} {r['max_von_mises_MPa']:8.3f} {r['max_bit_speed']:6.2f} "
            f"{r['min_bit_speed']:6.2f} {r['dominant_hz']:6.1f} {r['steps_per_s']:8.0f}"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()

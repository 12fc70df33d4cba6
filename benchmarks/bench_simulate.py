"""Benchmark of the nonlinear dynamics: wall time per simulated second, memory, scaling.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_simulate.py [--tf 0.5] [--profile]

Reports, at the paper's fidelity (500 elements, 49 modes + 4 static corrections, default
Δt) and the nominal operating point (20 m/h, 60 rpm):
- wall time per simulated second for one realisation, and per realisation in batches;
- peak memory (resident set);
- how the cost grows with the number of elements, of modes and the batch size;
- with ``--profile``, the top functions of a cProfile run.
Numba kernels are compiled (or loaded from the cache) by a warm-up run first.
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import io
import pstats
import resource
import time

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.model import build_model
from drillsim.simulate import simulate
from drillsim.units import M_PER_H, RPM

V0, OMEGA = 20 * M_PER_H, 60 * RPM


def seconds_per_simulated_second(model, settings, batch=1, repeats=1):
    nominal = model.parameters.bit_rock
    best = np.inf
    for _ in range(repeats):
        started = time.perf_counter()
        simulate(model, V0, OMEGA, settings, alpha=[nominal.alpha] * batch,
                 gamma=[nominal.gamma] * batch, mu=[nominal.mu] * batch, progress=False)
        best = min(best, time.perf_counter() - started)
    return best / settings.t_final


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tf", type=float, default=0.5, help="simulated time per run, s")
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    settings = SimulationSettings(t_final=args.tf, output_stride=100)
    base = ModelParameters()
    model = build_model(base)
    simulate(model, V0, OMEGA, dataclasses.replace(settings, t_final=0.01), progress=False)

    print(f"paper fidelity: {base.n_elements} elements, {model.basis.size} basis vectors, "
          f"dt = {settings.time_step:g} s, {args.tf:g} s simulated")
    single = seconds_per_simulated_second(model, settings, repeats=2)
    print(f"  one realisation: {single:.2f} s of wall time per simulated second")
    for batch in (4, 16):
        per = seconds_per_simulated_second(model, settings, batch=batch) / batch
        print(f"  batch of {batch:2d}: {per:.2f} s per realisation per simulated second "
              f"({single / per:.2f}x)")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"  peak resident memory of this process: {peak:.0f} MiB")

    print("scaling with elements (49 modes + 4 corrections):")
    for n_elements in (125, 250, 500, 1000):
        m = build_model(dataclasses.replace(base, n_elements=n_elements))
        print(f"  {n_elements:5d} elements: {seconds_per_simulated_second(m, settings):.2f} s/s")
    print("scaling with modes (500 elements):")
    for n_modes in (20, 49, 100, 150):
        m = build_model(dataclasses.replace(
            base, reduced_basis=dataclasses.replace(base.reduced_basis, n_modes=n_modes)))
        print(f"  {n_modes:5d} modes: {seconds_per_simulated_second(m, settings):.2f} s/s")

    if args.profile:
        profiler = cProfile.Profile()
        profiler.enable()
        simulate(model, V0, OMEGA, settings, progress=False)
        profiler.disable()
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(12)
        print(out.getvalue())


if __name__ == "__main__":
    main()

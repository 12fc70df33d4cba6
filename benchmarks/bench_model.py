"""Benchmark: build the paper's model (issue 2).

Times, for the default 500-element model (3006 DOF):

- ``assemble``: mesh and sparse [M], [K], [C], gravity load (build_finite_element_model);
- ``modes``: the default reduced basis, 49 modes + 4 static corrections (reduced_basis);
- ``static``: the static state under gravity with wall contact (static_equilibrium);
- ``all``: the three together (build_model).

Each stage is timed as the median of ``--repeat`` runs (default 5) after one warm-up run
(which loads the numba kernels from their cache). Memory per stage: the peak of Python and
numpy allocations traced by :mod:`tracemalloc` during one run, and the growth of the
process's peak resident set size over one run (Linux VmHWM, reset before the stage),
measured in a fresh child process per stage so that the stages do not mask each other;
it includes memory that tracemalloc does not see (SuperLU factors, ARPACK work arrays).
The process's maximum RSS (``resource.getrusage`` ru_maxrss) after the stage, imports
included, is also reported.

BLAS threads matter on a shared 2-core machine: run with ``OPENBLAS_NUM_THREADS=1`` (or
``OMP_NUM_THREADS=1``) to compare; the header line prints the setting.

Usage::

    python benchmarks/bench_model.py [--repeat 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc

STAGES = ("assemble", "modes", "static", "all")


def _stage_function(stage: str):
    """A zero-argument callable running one stage on the default parameters."""
    from drillsim.config import ModelParameters
    from drillsim.fe.assembly import build_finite_element_model
    from drillsim.fe.reduction import reduced_basis
    from drillsim.model.build import build_model
    from drillsim.model.static import static_equilibrium

    parameters = ModelParameters()
    fe = build_finite_element_model(parameters)
    return {
        "assemble": lambda: build_finite_element_model(parameters),
        "modes": lambda: reduced_basis(fe, parameters.reduced_basis),
        "static": lambda: static_equilibrium(fe),
        "all": lambda: build_model(parameters),
    }[stage]


def _max_rss_mib() -> float:
    """Peak resident set size of this process so far (getrusage ru_maxrss), MiB."""
    # ru_maxrss is in KiB on Linux (bytes on macOS).
    scale = 1.0 if sys.platform != "darwin" else 1.0 / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * scale / 1024.0


def _proc_status_mib(field: str) -> float | None:
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def _reset_peak_rss() -> bool:
    """Reset the kernel's RSS high-water mark (Linux: write 5 to /proc/self/clear_refs)."""
    try:
        with open("/proc/self/clear_refs", "w") as refs:
            refs.write("5")
        return True
    except OSError:
        return False


def _child(stage: str) -> None:
    """Run one stage once in this fresh process; print its peak RSS growth as JSON.

    Importing numba and scipy already raises ru_maxrss above what a stage adds, so on
    Linux the high-water mark is reset before the stage and read back after it (VmHWM);
    elsewhere the growth of ru_maxrss is reported, a lower bound.
    """
    run = _stage_function(stage)
    if _reset_peak_rss() and _proc_status_mib("VmHWM") is not None:
        before = _proc_status_mib("VmRSS")
        run()
        growth = _proc_status_mib("VmHWM") - before
    else:
        before = _max_rss_mib()
        run()
        growth = _max_rss_mib() - before
    print(json.dumps({"growth_mib": growth, "max_rss_mib": _max_rss_mib()}))


def measure(stage: str, repeat: int) -> dict:
    """Median wall time, tracemalloc peak and max-RSS growth of one stage."""
    run = _stage_function(stage)
    started = time.perf_counter()
    run()  # warm-up: numba cache load, first-call allocations
    first = time.perf_counter() - started
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        run()
        times.append(time.perf_counter() - started)
    tracemalloc.start()
    run()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    child = subprocess.run(
        [sys.executable, __file__, "--child", stage], check=True, capture_output=True, text=True
    )
    rss = json.loads(child.stdout.strip().splitlines()[-1])
    return {
        "stage": stage,
        "first_s": first,
        "median_s": statistics.median(times),
        "min_s": min(times),
        "max_s": max(times),
        "tracemalloc_peak_mib": peak / 2**20,
        "peak_rss_growth_mib": rss["growth_mib"],
        "max_rss_mib": rss["max_rss_mib"],
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--child", choices=STAGES, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        _child(args.child)
        return 0
    import numpy
    import scipy

    results = [measure(stage, args.repeat) for stage in STAGES]
    if args.json:
        print(json.dumps(results, indent=1))
        return 0
    print(f"# Model build, 500 elements / 3006 DOF; median of {args.repeat} runs")
    print(
        f"# Python {platform.python_version()}, numpy {numpy.__version__}, scipy {scipy.__version__}, "
        f"{platform.machine()}, {len(os.sched_getaffinity(0))} cores, "
        f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, "
        f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}"
    )
    print(
        "| stage | median (s) | min–max (s) | first call (s) | tracemalloc peak (MiB) | "
        "peak RSS growth (MiB) | process max RSS (MiB) |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in results:
        print(
            f"| {r['stage']} | {r['median_s']:.3f} | {r['min_s']:.3f}–{r['max_s']:.3f} | "
            f"{r['first_s']:.3f} | {r['tracemalloc_peak_mib']:.1f} | "
            f"{r['peak_rss_growth_mib']:.1f} | {r['max_rss_mib']:.0f} |"
        )
    total = next(r for r in results if r["stage"] == "all")["median_s"]
    target = 5.0
    print(
        f"\nall: {total:.2f} s (target < {target:.0f} s): {'OK' if total < target else 'TOO SLOW'}"
    )
    return 0 if total < target else 1


if __name__ == "__main__":
    raise SystemExit(main())

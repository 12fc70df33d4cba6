"""Time the current sources against an older git revision in the same run (issue 19, item 5).

    OPENBLAS_NUM_THREADS=1 python benchmarks/compare_revisions.py [--old 8246856] [--tf 1.0]
        [--repeats 3] [--cases resting straight paper] [--json OUT.json]

Prints a Markdown table ready for BENCHMARKS.md: per case the median wall time per
simulated second of the old and of the new sources, the ratio old/new of each pair and
their median (the speed-up: > 1 means the new sources are faster, < 1 slower), the
median accepted steps per simulated second, and the settings each side ran with.

What is compared
----------------
One realisation, the nominal bit-rock parameters, at:

1. ``resting``: the static start (the pipe resting on the wall, ``model.initial_state:
   static``, the default), 20 m/h, 60 rpm;
2. ``straight``: the straight start (released centred: the impact regime), 35 m/h,
   60 rpm. Both revisions select it with ``model.initial_state: straight`` (a field of
   ``ModelParameters``; ``benchmarks/bench_simulate.py`` of both builds it with
   ``ModelParameters.from_dict({"initial_state": "straight"})``), here set over the
   default config;
3. ``paper``: ``config/paper.yaml`` merged over ``config/config.yaml`` (as the pipeline
   merges them), 35 m/h, 60 rpm.

Each side runs with ITS OWN ``config/config.yaml`` (and ``paper.yaml``): the ``model:`` and
``simulation:`` sections of that revision, so the old code runs at its old defaults and the
new code at its new, verified defaults (the issue asks for the new at equal or better
verified accuracy). Only ``simulation.t_final`` is replaced by ``--tf`` and, where the
revision has it, ``simulation.t_start`` by 0 and ``simulation.window`` by ``fixed`` (the
window of the observables over the whole run, as the old revision, which has neither,
always computes them). The basis, step
tolerance and damping of each side are printed with the table.

How
---
The old sources are extracted with ``git archive <rev> src config`` into
``<workdir>/<commit>/`` (default workdir ``~/.cache/drillsim/compare_revisions``; kept, so a
later run reuses the tree and its compiled kernels). Every measurement is a fresh
``python -c`` subprocess with ``PYTHONPATH=<that revision's src>``, ``OPENBLAS_NUM_THREADS=1``,
``NUMBA_NUM_THREADS=1`` and ``DRILLSIM_KERNEL_CACHE=<workdir>/<commit or current>/numba``
(both revisions' ``drillsim._kernel_cache`` read it; each side has its own directory, so
the two never share or overwrite compiled kernels). The subprocess loads the config,
builds the model (not timed), runs ``warm_up()`` and a 5 ms simulation of the same case
(compiles the kernels or loads them from the cache; not timed; the first run of a revision
compiles for 1-2 min), then times ``simulate(...)`` over ``--tf`` simulated seconds and
prints JSON (wall s, steps, simulated s, settings). Only APIs present in both revisions are
used (``load_config``, ``ModelParameters.from_dict``, ``SimulationSettings.from_dict``,
``build_model``, ``simulate``, ``warm_up``); fields one revision lacks are probed.

``--repeats`` pairs per case, alternating which side runs first (old-new, new-old, ...) so
that a drift of the machine's load hits both alike. The CPU model and the load average at
the start and the end are printed; run it on a quiet machine (the lead's numbers in
BENCHMARKS.md say the load).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OLD = "8246856"
MARKER = "COMPARE_RESULT "

#: case name -> (label, V0 m/h, Omega rpm, config files of the revision, model keys set)
CASES = {
    "resting": ("resting start, 20 m/h, 60 rpm, default config", 20.0, 60.0, ["config.yaml"], {}),
    "straight": (
        "straight start (impacts), 35 m/h, 60 rpm, default config",
        35.0,
        60.0,
        ["config.yaml"],
        {"initial_state": "straight"},
    ),
    "paper": (
        "config/paper.yaml physics, 35 m/h, 60 rpm",
        35.0,
        60.0,
        ["config.yaml", "paper.yaml"],
        {},
    ),
}

# Runs in the subprocess, against either revision: only names both revisions have.
MEASURE = r"""
import dataclasses, json, sys, time
args = json.loads(sys.argv[1])
import drillsim
from drillsim.config import ModelParameters, SimulationSettings, load_config
from drillsim.dynamics.simulate import simulate, warm_up
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, RPM

config = load_config(*args["configs"])
model_section = dict(config.get("model") or {})
model_section.update(args["model"])
simulation_section = dict(config.get("simulation") or {})
simulation_section["t_final"] = args["tf"]
fields = {f.name for f in dataclasses.fields(SimulationSettings)}
if "t_start" in fields:
    simulation_section["t_start"] = 0.0
if "window" in fields:  # a fixed window over the whole run, as revisions without it have
    simulation_section.update({"window": "fixed", "window_length": 0.0})
settings = SimulationSettings.from_dict(simulation_section)
model = build_model(ModelParameters.from_dict(model_section))
v0, omega = args["v0"] * M_PER_H, args["omega"] * RPM
started = time.perf_counter()
warm_up()
simulate(model, v0, omega, dataclasses.replace(settings, t_final=min(5e-3, args["tf"])),
         progress=False)
warm = time.perf_counter() - started
started = time.perf_counter()
result = simulate(model, v0, omega, settings, progress=False)
wall = time.perf_counter() - started
p, basis = model.parameters, model.parameters.reduced_basis
print("COMPARE_RESULT " + json.dumps({
    "wall": wall, "warm_up": warm, "simulated": float(result.t_final),
    "steps": int(result.n_steps), "iterations": int(result.n_iterations),
    "rejected": int(result.n_rejected), "status": int(max(result.status)),
    "failure": [str(r) for r in result.failure_reason if r],
    "rop_m_per_h": float(result.rop[0] / M_PER_H),
    "drillsim": drillsim.__file__, "kernel_cache": getattr(drillsim, "KERNEL_CACHE_DIR", ""),
    "settings": {
        "n_elements": p.n_elements, "basis_vectors": int(model.basis.size),
        "n_modes": basis.n_modes, "cutoff_hz": basis.cutoff_hz,
        "axial_torsional_cutoff_hz": getattr(basis, "axial_torsional_cutoff_hz", None),
        "static_corrections": list(basis.static_corrections),
        "damping": p.damping, "damping_stiffness": getattr(p, "damping_stiffness", 0.0),
        "strain_measure": p.strain_measure, "initial_state": p.initial_state,
        "step_control": settings.step_control, "step_tolerance": settings.step_tolerance,
        "iteration": settings.iteration, "tolerance": settings.tolerance,
        "max_time_step": settings.max_time_step,
        "energy_tolerance": settings.energy_tolerance,
    },
}))
"""


def git(*args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(ROOT), *args], check=True, capture_output=True, text=True
    ).stdout.strip()


def old_tree(commit: str, workdir: Path) -> Path:
    """``src`` and ``config`` of ``commit`` under ``workdir/<commit>/tree`` (extracted once)."""
    tree = workdir / commit[:12] / "tree"
    done = tree / ".extracted"
    if not done.exists():
        shutil.rmtree(tree, ignore_errors=True)
        tree.mkdir(parents=True)
        archive = subprocess.Popen(
            ["git", "-C", str(ROOT), "archive", commit, "src", "config"], stdout=subprocess.PIPE
        )
        subprocess.run(["tar", "-x", "-C", str(tree)], stdin=archive.stdout, check=True)
        if archive.wait() != 0:
            raise SystemExit(f"git archive {commit} failed")
        done.write_text(commit + "\n")
    return tree


def sides(old_rev: str, workdir: Path) -> dict[str, dict]:
    """The two source trees: commit, src, config directory, kernel cache of each."""
    old_commit = git("rev-parse", "--verify", f"{old_rev}^{{commit}}")
    new_commit = git("rev-parse", "HEAD")
    dirty = bool(git("status", "--porcelain", "--", "src", "config"))
    tree = old_tree(old_commit, workdir)
    return {
        "old": {
            "commit": old_commit,
            "label": old_commit[:7],
            "root": tree,
            "cache": workdir / old_commit[:12] / "numba",
        },
        "new": {
            "commit": new_commit,
            "label": new_commit[:7] + (" + uncommitted changes" if dirty else ""),
            "root": ROOT,
            "cache": workdir / "current" / "numba",
        },
    }


def measure(side: dict, case: str, tf: float) -> dict:
    """One timed simulation of ``case`` in a fresh interpreter on ``side``'s sources."""
    _, v0, omega, configs, model = CASES[case]
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    env.update(
        PYTHONPATH=str(side["root"] / "src"),
        OPENBLAS_NUM_THREADS="1",
        OMP_NUM_THREADS="1",
        NUMBA_NUM_THREADS="1",
        DRILLSIM_KERNEL_CACHE=str(side["cache"]),
    )
    args = {
        "configs": [str(side["root"] / "config" / name) for name in configs],
        "model": model,
        "v0": v0,
        "omega": omega,
        "tf": tf,
    }
    proc = subprocess.run(
        [sys.executable, "-c", MEASURE, json.dumps(args)],
        env=env,
        cwd=side["root"],
        stdout=subprocess.PIPE,
        text=True,
    )
    lines = [line for line in proc.stdout.splitlines() if line.startswith(MARKER)]
    if proc.returncode != 0 or not lines:
        raise SystemExit(f"{case} on {side['label']} failed (exit {proc.returncode})")
    run = json.loads(lines[-1][len(MARKER) :])
    expected = (Path(side["root"]) / "src" / "drillsim").resolve()
    if Path(run["drillsim"]).resolve().parent != expected:
        raise SystemExit(f"{side['label']}: imported {run['drillsim']}, not {expected}")
    return run


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def load_average() -> str:
    return " / ".join(f"{x:.2f}" for x in os.getloadavg())


def run_all(revisions: dict, cases: list[str], tf: float, repeats: int) -> dict:
    """``repeats`` pairs per case, alternating which side runs first."""
    results = {case: {"old": [], "new": []} for case in cases}
    for case in cases:
        for pair in range(repeats):
            order = ("old", "new") if pair % 2 == 0 else ("new", "old")
            for name in order:
                started = time.perf_counter()
                run = measure(revisions[name], case, tf)
                results[case][name].append(run)
                print(
                    f"  {case} pair {pair + 1}/{repeats} {name} ({revisions[name]['label']}): "
                    f"{run['wall'] / run['simulated']:.3f} s/s, "
                    f"{run['steps'] / run['simulated']:.0f} steps/s "
                    f"(process {time.perf_counter() - started:.0f} s)",
                    file=sys.stderr,
                    flush=True,
                )
    return results


def summarise(runs: dict) -> dict:
    """Medians per side, the per-pair ratios old/new and their median."""
    per_s = {name: [r["wall"] / r["simulated"] for r in runs[name]] for name in ("old", "new")}
    steps = {name: [r["steps"] / r["simulated"] for r in runs[name]] for name in ("old", "new")}
    ratios = [old / new for old, new in zip(per_s["old"], per_s["new"], strict=True)]
    return {
        "wall_per_s": {k: statistics.median(v) for k, v in per_s.items()},
        "steps_per_s": {k: statistics.median(v) for k, v in steps.items()},
        "ratios": ratios,
        "speed_up": statistics.median(ratios),
        "failures": {
            name: sorted({f for r in runs[name] for f in r["failure"]}) for name in ("old", "new")
        },
    }


def settings_row(case: str, side: str, label: str, s: dict) -> str:
    cut = s["axial_torsional_cutoff_hz"]
    modes = f"{s['n_modes']}" if s["cutoff_hz"] is None else f"< {s['cutoff_hz']:g} Hz"
    modes += "" if cut is None else f" + axial/torsional < {cut:g} Hz"
    corrections = ", ".join(s["static_corrections"]) or "none"
    return (
        f"| {case} | {side} {label} | {s['basis_vectors']} | {modes} | {corrections} | "
        f"{s['n_elements']} | {s['step_tolerance']:g} | {s['damping']:g} 1/s, "
        f"{s['damping_stiffness']:g} s | {s['strain_measure']} | {s['initial_state']} |"
    )


def markdown(revisions, results, summary, meta) -> str:
    old, new = revisions["old"]["label"], revisions["new"]["label"]
    lines = [
        f"Old {old} against new {new}, same run, alternating; one realisation, nominal "
        f"bit-rock parameters, {meta['tf']:g} s simulated, {meta['repeats']} pair(s) per "
        f"case, OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1. CPU: {meta['cpu']}; load "
        f"average (1, 5, 15 min) {meta['load_start']} at the start, {meta['load_end']} at "
        "the end.",
        "",
        f"| case | {old}: s/s | {new}: s/s | old/new per pair | speed-up (median) | "
        f"{old}: steps/s | {new}: steps/s |",
        "|---|---|---|---|---|---|---|",
    ]
    for case, s in summary.items():
        ratios = ", ".join(f"{r:.2f}" for r in s["ratios"])
        lines.append(
            f"| {CASES[case][0]} | {s['wall_per_s']['old']:.3f} | {s['wall_per_s']['new']:.3f} "
            f"| {ratios} | **{s['speed_up']:.2f}×** | {s['steps_per_s']['old']:.0f} | "
            f"{s['steps_per_s']['new']:.0f} |"
        )
    lines += [
        "",
        "(s/s: wall time per simulated second; speed-up > 1: the new sources are faster.)",
        "",
        "| case | side | basis vectors | modes | static corrections | elements | "
        "step_tolerance | damping c, β | strain | initial state |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for case in summary:
        for side in ("old", "new"):
            settings = results[case][side][0]["settings"]
            lines.append(settings_row(case, side, revisions[side]["label"], settings))
    for case, s in summary.items():
        for side, failures in s["failures"].items():
            if failures:
                lines.append(f"\n**{case}, {side}: failed runs**: {'; '.join(failures)}")
    lines.append(f"\nCommits: old {revisions['old']['commit']}, new {revisions['new']['commit']}.")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--old", default=DEFAULT_OLD, help="older git revision (default %(default)s)"
    )
    parser.add_argument("--tf", type=float, default=1.0, help="simulated time per run, s")
    parser.add_argument("--repeats", type=int, default=3, help="pairs (old, new) per case")
    parser.add_argument(
        "--cases", nargs="+", choices=list(CASES), default=list(CASES), help="cases to run"
    )
    parser.add_argument("--json", type=Path, help="also write every run and the summary here")
    parser.add_argument(
        "--workdir",
        type=Path,
        default=Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
        / "drillsim"
        / "compare_revisions",
        help="old source trees and both sides' kernel caches (default %(default)s)",
    )
    args = parser.parse_args()
    if args.repeats < 1 or args.tf <= 0:
        parser.error("--repeats must be >= 1 and --tf > 0")
    revisions = sides(args.old, args.workdir)
    meta = {"tf": args.tf, "repeats": args.repeats, "cpu": cpu_model()}
    meta["load_start"] = load_average()
    print(
        f"old {revisions['old']['label']} ({revisions['old']['root']}), new "
        f"{revisions['new']['label']} ({revisions['new']['root']}); the first run of each "
        "side may compile the kernels (1-2 min, not timed)",
        file=sys.stderr,
        flush=True,
    )
    results = run_all(revisions, args.cases, args.tf, args.repeats)
    meta["load_end"] = load_average()
    summary = {case: summarise(results[case]) for case in args.cases}
    print(markdown(revisions, results, summary, meta))
    if args.json:
        plain = {
            k: {**v, "root": str(v["root"]), "cache": str(v["cache"])} for k, v in revisions.items()
        }
        args.json.write_text(
            json.dumps(
                {"meta": meta, "revisions": plain, "runs": results, "summary": summary}, indent=1
            )
            + "\n"
        )


if __name__ == "__main__":
    main()

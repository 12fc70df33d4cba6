"""Benchmark: what SLURM costs the pipeline (issue 12), on a running cluster.

Needs a SLURM cluster reachable from here (``make slurm-up`` brings up the single-node one
of scripts/slurm-local.sh); without one it says so and exits 0 (``make bench`` runs it).

Measures:

- ``sbatch``: wall time of one submission (``sbatch --parsable --wrap true``), median of
  ``--submissions`` (default 20);
- ``squeue``: wall time of one status query as the Snakemake plugin makes it (``squeue
  --states=all --name RUN``, one call for every job of a run), with those jobs queued;
- ``latency``: submission to COMPLETED of a job doing nothing on an idle node, polled
  every 0.05 s (scheduling, launch, completion), median of 3;
- the tiny study (config/tiny.yaml, 23 jobs) end to end, locally (``--cores 2``) and through
  ``--profile profiles/slurm``, each in a fresh copy of the workflow, and per SLURM job:
  its elapsed time in SLURM minus the time of its command (the job's benchmark file): the
  job's own overhead (two Snakemake start-ups inside the job, srun, scheduling).

Usage::

    python benchmarks/bench_slurm.py [--submissions 20] [--skip-pipeline] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def run(command, **kwargs):
    return subprocess.run(command, capture_output=True, text=True, check=True, **kwargs)


def cluster_problem() -> str | None:
    if shutil.which("sbatch") is None:
        return "sbatch not found"
    result = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
    if result.returncode != 0:
        return (result.stderr.strip().splitlines() or ["sinfo failed"])[-1]
    if "idle" not in result.stdout.split():
        return f"no idle node (sinfo: {result.stdout.split()})"
    return None


def wait_gone(name: str) -> None:
    """Until every job of the given name has finished."""
    while run(["squeue", "-h", "--name", name, "-o", "%i"]).stdout.strip():
        time.sleep(0.1)


def bench_submission(count: int) -> dict:
    name = f"bench-{uuid.uuid4().hex[:8]}"
    # A job that does nothing: what is timed is SLURM's own work.
    submit_true = ["sbatch", "--parsable", "--job-name", name, "--output", "/dev/null"]
    submit_true += ["--mem", "10", "-t", "1", "--wrap", "true"]
    submit = []
    for _ in range(count):
        started = time.perf_counter()
        run(submit_true)
        submit.append(time.perf_counter() - started)
    query = []
    for _ in range(count):
        started = time.perf_counter()
        run(["squeue", "--format=%i|%T", "--states=all", "--noheader", "--name", name])
        query.append(time.perf_counter() - started)
    wait_gone(name)
    latency = []
    for _ in range(3):
        started = time.perf_counter()
        job = run(submit_true).stdout.strip()
        while (
            run(["squeue", "-h", "-j", job, "--states=all", "-o", "%T"]).stdout.strip()
            != "COMPLETED"
        ):
            time.sleep(0.05)
        latency.append(time.perf_counter() - started)
    return {
        "sbatch_s": statistics.median(submit),
        "squeue_s": statistics.median(query),
        "latency_s": statistics.median(latency),
        "submissions": count,
    }


def workdir(root: Path) -> Path:
    root.mkdir(parents=True)
    shutil.copy2(REPO / "Snakefile", root / "Snakefile")
    for name in ("workflow", "config", "profiles"):
        shutil.copytree(REPO / name, root / name)
    return root


def pipeline(root: Path, *args: str) -> tuple[float, str]:
    env = dict(os.environ, PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}")
    started = time.perf_counter()
    result = subprocess.run(
        [str(BIN / "snakemake"), *args, "all", "--configfile", "config/tiny.yaml"],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
    )
    elapsed = time.perf_counter() - started
    if result.returncode != 0:
        raise SystemExit(f"bench_slurm: pipeline failed in {root}:\n{result.stderr[-3000:]}")
    return elapsed, result.stdout + result.stderr


def job_seconds(root: Path) -> list[float]:
    """Wall time of every job's command (Snakemake benchmark files)."""
    times = []
    for path in (root / "results" / "benchmarks").rglob("*.tsv"):
        with open(path) as handle:
            times.append(float(next(csv.DictReader(handle, delimiter="\t"))["s"]))
    return times


def slurm_elapsed(job_ids: list[str]) -> list[float]:
    """Elapsed time (s) of finished SLURM jobs, from squeue (MinJobAge keeps them listed)."""
    out = run(["squeue", "-h", "--states=all", "-j", ",".join(job_ids), "-o", "%i|%M"]).stdout
    elapsed = []
    for line in out.split():
        _, text = line.split("|")
        parts = [int(p) for p in re.split("[:-]", text)]
        seconds = 0
        for part in parts:
            seconds = seconds * 60 + part
        elapsed.append(float(seconds))
    return elapsed


def bench_pipeline() -> dict:
    with tempfile.TemporaryDirectory(prefix="bench-slurm-") as tmp:
        local, _ = pipeline(workdir(Path(tmp) / "local"), "--cores", "2")
        root = workdir(Path(tmp) / "slurm")
        cluster, text = pipeline(root, "--profile", "profiles/slurm", "--slurm-no-account")
        jobs = re.findall(r"has been submitted with SLURM jobid (\d+)", text)
        elapsed = slurm_elapsed(jobs)
        commands = job_seconds(root)
        overhead = (sum(elapsed) - sum(commands)) / len(jobs)
        return {
            "local_s": local,
            "slurm_s": cluster,
            "slurm_jobs": len(jobs),
            "job_command_mean_s": statistics.mean(commands),
            "slurm_job_elapsed_mean_s": statistics.mean(elapsed),
            "overhead_per_job_s": overhead,
        }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--submissions", type=int, default=20)
    parser.add_argument("--skip-pipeline", action="store_true")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    problem = cluster_problem()
    if problem:
        print(f"bench_slurm: skipped, no SLURM cluster ({problem}); `make slurm-up` starts one")
        return 0
    load = os.getloadavg()[0]
    results = {"load_average_1min": load, **bench_submission(args.submissions)}
    if not args.skip_pipeline:
        results.update(bench_pipeline())
    if args.json:
        print(json.dumps(results, indent=1))
        return 0
    print(f"SLURM {run(['sinfo', '-V']).stdout.strip()}, load average {load:.2f} at start")
    print(f"sbatch (one submission)          {1000 * results['sbatch_s']:8.1f} ms")
    print(f"squeue (one status query)        {1000 * results['squeue_s']:8.1f} ms")
    print(f"submit -> COMPLETED, empty job   {results['latency_s']:8.2f} s")
    if not args.skip_pipeline:
        print(f"tiny study, local --cores 2      {results['local_s']:8.1f} s")
        print(
            f"tiny study, --profile slurm      {results['slurm_s']:8.1f} s "
            f"({results['slurm_jobs']} SLURM jobs)"
        )
        print(
            f"per SLURM job: elapsed {results['slurm_job_elapsed_mean_s']:.1f} s, its command "
            f"{results['job_command_mean_s']:.1f} s, overhead "
            f"{results['overhead_per_job_s']:.1f} s"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

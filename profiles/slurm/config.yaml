# SLURM execution profile for the drillsim pipeline -- UNTESTED (no SLURM cluster was
# available when it was written; check it against your site before a long run).
#
#   pip install snakemake-executor-plugin-slurm
#   snakemake --profile profiles/slurm all --configfile config/paper.yaml
#
# Syntax of snakemake-executor-plugin-slurm (Snakemake >= 8). Replace the account and
# partition. Runtimes are minutes and assume the paper config (t_final 10 s, 500 elements,
# dt 2e-4: ~35 s per nominal cell, ~5 min per block of 16 realisations on one core,
# README.md "Pipeline"); the shared file system must hold the package's numba cache.
executor: slurm
jobs: 200                       # jobs in the queue at once
latency-wait: 60                # s to wait for outputs to appear on the shared file system
rerun-incomplete: true
printshellcmds: true
keep-going: true                # a failed cell does not stop the others
restart-times: 1

default-resources:
  slurm_account: "CHANGE_ME"
  slurm_partition: "CHANGE_ME"
  runtime: 15                   # min
  mem_mb: 2000
  cpus_per_task: 1

set-resources:
  simulate_nominal:
    runtime: 15
    mem_mb: 1500
  simulate_block:
    runtime: 45                 # 16 realisations x 10 s, with margin for step halvings
    mem_mb: 3000
  aggregate:
    runtime: 30
    mem_mb: 8000                # opens ~1460 cell files

# Workflow profile of the drillsim pipeline: Snakemake (>= 8) reads it on every run of this
# Snakefile, with or without another --profile (`--workflow-profile none` turns it off).
#
# rerun-incomplete: a job interrupted by a stop of Snakemake (SIGINT to its PID, a hard
# kill, a node lost) leaves its output flagged "incomplete"; without this the next plain
# run refuses to start (IncompleteFilesException). With it, that run redoes those jobs
# (and only those). Outputs are written atomically, so no half-written file is ever kept.
rerun-incomplete: true

# Workflow profile of the drillsim pipeline: Snakemake (>= 8) reads it on every run of this
# Snakefile, with or without another --profile (`--workflow-profile none` turns it off).
#
# rerun-incomplete: a job interrupted by a stop of Snakemake (SIGINT to its PID, a hard
# kill, a node lost) leaves its output flagged "incomplete"; without this the next plain
# run refuses to start (IncompleteFilesException). With it, that run redoes those jobs
# (and only those). Outputs are written atomically, so no half-written file is ever kept.
rerun-incomplete: true
#
# scheduler: greedy. Snakemake's default ILP scheduler solves an integer program each time
# a job ends; with the paper's grids (hundreds of pending jobs) its process took 24-43 % of
# one of the 2 cores (measured on config/paper_grids.yaml, 300 jobs to go), against 3 % with
# the greedy one. Every job here has threads: 1 and the same resources, where the ILP's
# choice gains nothing.
scheduler: greedy

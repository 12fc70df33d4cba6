#!/usr/bin/env bash
# Run by Snakemake inside the new conda environment of drillsim.yaml, once, after creating
# it: installs drillsim (the `drillsim` command) from the checkout whose Snakefile runs the
# pipeline (DRILLSIM_REPO, set by workflow/rules/common.smk), editable and without
# dependencies (the environment has them).
set -euo pipefail
python -m pip install --no-deps --no-build-isolation --editable "${DRILLSIM_REPO:?set by workflow/rules/common.smk}"

# Configuration checks, grids and fingerprints shared by every rule.
#
# The config is validated against workflow/schemas/config.schema.yaml (defaults filled
# in, unknown keys rejected), then checked by drillsim.study.check_config for what a
# schema cannot say (inverted windows, R_bh > R_ext, ...). Any error stops the run before
# a job starts, with one line naming the key; nothing is written.

import os
import shlex
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from drillsim import study
from drillsim.config import ConfigError


def _validated_config(config):
    # A config error is one line on stderr and exit status 1 (study.config_error_exit):
    # raising here would wrap it in a WorkflowError header and traceback lines.
    import yaml

    with open(workflow.source_path("../schemas/config.schema.yaml")) as handle:
        study.coerce_numeric_strings(config, yaml.safe_load(handle))  # 2e-4 read as a string
    try:
        validate(config, "../schemas/config.schema.yaml")
    except WorkflowError as error:
        # snakemake.utils.validate raises from the jsonschema ValidationError.
        cause = error.__cause__ or error.__context__
        if hasattr(cause, "absolute_path"):
            study.config_error_exit(f"invalid config: {study.describe_validation_error(cause)}")
        raise
    try:
        return study.check_config(config)
    except ConfigError as error:
        study.config_error_exit(f"invalid config: {error}")


PLAN = _validated_config(config)
for _warning in study.config_warnings(config):
    print(f"drillsim: warning: {_warning}", file=sys.stderr)

# Single-threaded BLAS/numba in every job: parallelism comes from running jobs side by
# side (BENCHMARKS.md: threaded OpenBLAS is 7-10x slower on 2 shared cores).
shell.prefix("export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 NUMBA_NUM_THREADS=1; ")
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

# The drillsim command of the interpreter running Snakemake (same environment).
DRILLSIM = f"{shlex.quote(sys.executable)} -m drillsim"

# Snakemake's `code` trigger sees only a rule's own text, not the library it calls: the
# rules declare fingerprints of the library sources as params instead.
PHYSICS_SOURCE = study.source_fingerprint()
ANALYSIS_SOURCE = study.source_fingerprint(include=study.ANALYSIS_MODULES)
PLOTS_SOURCE = study.source_fingerprint(include=("plots.py",))

# What each kind of job depends on, as one-line YAML (also its params: a change reruns it).
MODEL_CONFIG = study.job_config_text({"model": study.model_section(config)})
NOMINAL_CONFIG = study.job_config_text(study.nominal_job_config(config))
BLOCK_CONFIG = study.job_config_text(study.block_job_config(config))

NOMINAL_CELLS = PLAN.nominal_cells
STOCHASTIC_CELLS = PLAN.stochastic_cells
CELL = "V0~{V0}/Omega~{Omega}"

wildcard_constraints:
    V0=r"\d+\.\d{3}",
    Omega=r"\d+\.\d{3}",
    block=r"\d+",


def nominal_files(cells=None):
    """Nominal cell files of the given cells (default: both grids)."""
    return [study.nominal_path(c) for c in (NOMINAL_CELLS if cells is None else cells)]


def block_files():
    """Every block file of the Monte Carlo study."""
    return [study.block_path(c, k) for c in STOCHASTIC_CELLS for k in range(PLAN.n_blocks)]


def block_range(wildcards):
    """START:STOP of the realisations of a block (depends on n_realizations only for the last)."""
    indices = PLAN.block_realizations(int(wildcards.block))
    return f"{indices.start}:{indices.stop}"


def analysis_params():
    """Post-processing settings shared by aggregate, optimize and convergence."""
    return study.canonical_json({
        "uts_pa": PLAN.uts, "p_risk": PLAN.p_risk, "confidence": PLAN.confidence,
        "efficiency_stress_limit": PLAN.efficiency_stress_limit,
        "efficiency_window": [PLAN.efficiency_window.V0_m_per_h, PLAN.efficiency_window.Omega_rpm],
        "rop_window": [PLAN.rop_window.V0_m_per_h, PLAN.rop_window.Omega_rpm],
        "n_realizations": PLAN.n_realizations,
    })


FIGURES = ["efficiency", "stress_margin", "rop", "mean_rop", "p_constraint", "optima",
           "time_histories", "convergence"]

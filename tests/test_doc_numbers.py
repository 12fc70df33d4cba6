"""The documentation's numbers come from the code, not from memory (issue 27, item 5).

docs/model.md's tables of choices state each key's default: they must be the schema's,
the one source of the defaults. README's cost table states each shipped config's jobs:
they must be the study's jobs as the workflow lays them out
(:func:`drillsim.pipeline.estimate.study_jobs`), which must be the jobs Snakemake plans
for a study from nothing; README's example of the estimate line must be what the estimate
prints for the default config.
"""

import re
from fractions import Fraction

import pytest
from pipeline_support import make_workdir, planned_jobs
from study_support import REPO

from drillsim.config import load_config, schema_default, validate_config
from drillsim.pipeline.estimate import estimate, study_jobs
from drillsim.pipeline.grids import study_name

#: A row of a table of choices: ``| name | `section.key` | default | ...``.
CHOICE_ROW = re.compile(r"^\|[^|]*\| `([a-z_]+(?:\.[a-z_]+)+)` \| ([^|]*) \|")

#: SI factors of the units the tables write defaults in (others: the SI unit itself).
UNITS = {"GPa": 1e9, "MPa": 1e6, "kN": 1e3, "mm": 1e-3}


def stated_default(cell, default):
    """Whether a table cell states ``default``: a number (with its unit, or a fraction),
    a word or `code` (a string, None as ``none``, a list as its items)."""
    text = cell.strip()
    if default is None:
        return text.split()[0] in ("none", "`null`", "null")
    if isinstance(default, (tuple, list)):
        items = [t.strip(" `[]") for t in re.split(r",", text.split("(")[0])]
        return [str(d) for d in default] == [i for i in items if i]
    if isinstance(default, str):
        return text.split()[0].strip("`") == default
    number = re.match(r"^([-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?(?:/\d+)?)(?:\s+([A-Za-z]+))?", text)
    if number is None:
        return False
    value = float(Fraction(number.group(1))) if "/" in number.group(1) else float(number.group(1))
    value *= UNITS.get(number.group(2) or "", 1.0)
    return value == pytest.approx(float(default), rel=1e-12, abs=1e-300)


def stale_defaults(text):
    """``line: key: stated (schema: default)`` for each row stating another default."""
    out = []
    for number, line in enumerate(text.splitlines(), 1):
        match = CHOICE_ROW.match(line)
        if match:
            key, cell = match.groups()
            default = schema_default(key)
            if not stated_default(cell, default):
                out.append(f"{number}: {key}: {cell.strip()!r} (schema: {default!r})")
    return out


def test_the_model_documents_the_schemas_defaults():
    text = (REPO / "docs" / "model.md").read_text()
    assert len([line for line in text.splitlines() if CHOICE_ROW.match(line)]) > 40
    assert stale_defaults(text) == []


def test_a_stale_default_is_seen():
    rows = (
        "| s | `simulation.step_tolerance` | 2.5e-8 | [choice] | |\n"
        "| k | `model.shear_factor` | 6/7 | [paper] | |\n"
        "| m | `model.reduced_basis.n_modes` | 98 | [paper] | |\n"
        "| c | `model.reduced_basis.cutoff_hz` | none | [choice] | |\n"
        "| E | `model.young_modulus` | 203 GPa | [paper] | |\n"
    )
    assert stale_defaults(rows) == [
        "1: simulation.step_tolerance: '2.5e-8' (schema: 3e-06)",
        "3: model.reduced_basis.n_modes: '98' (schema: 49)",
    ]


# ------------------------------------------------------------------------ the jobs


def config_of(name):
    """The validated config of a shipped config file, its study named as the Snakefile
    names it."""
    files = [REPO / "config" / "config.yaml"] + ([REPO / "config" / name] if name else [])
    config = validate_config(load_config(*files))
    config["study"]["name"] = study_name(config, [str(f) for f in files[1:]])
    return config


def readme_jobs():
    """{config file: jobs} of README's cost table."""
    text = (REPO / "README.md").read_text()
    table = text.split("### Cost", 1)[1]
    rows = re.findall(r"^\| `([\w.]+\.yaml)` \([^|]*\) \| (\d+) \|", table, re.MULTILINE)
    return {name: int(jobs) for name, jobs in rows}


def test_the_readme_states_each_configs_jobs():
    stated = readme_jobs()
    assert set(stated) == {"tiny.yaml", "config.yaml", "paper_grids.yaml", "paper.yaml"}
    actual = {
        name: len(study_jobs(config_of(None if name == "config.yaml" else name))) for name in stated
    }
    assert stated == actual


def test_the_readme_shows_the_default_estimate_as_printed():
    text = " ".join((REPO / "README.md").read_text().split())
    config = config_of(None)
    # A study from nothing: Snakemake plans every job (`all` is not a file of its plan).
    pending = [(job.rule, job.output or job.rule) for job in study_jobs(config)]
    line = estimate(config, cores=2, pending=[p for p in pending if p[0] != "all"]).line()
    shown = line.split(" (cost model")[0]  # the README elides the rest
    assert f"`drillsim: {shown} ...`" in text


@pytest.mark.parametrize(
    "name",
    [None, pytest.param("paper.yaml", marks=pytest.mark.slow)],  # the paper's dry run: ≈ 15 s
    ids=["config.yaml", "paper.yaml"],
)
def test_the_study_jobs_are_the_jobs_snakemake_plans(name, tmp_path):
    # The count the docs and the estimate use is Snakemake's, for a study from nothing.
    workdir = make_workdir(tmp_path / "work")
    planned = planned_jobs(workdir, config=f"config/{name or 'config.yaml'}")
    assert sum(planned.values()) == len(study_jobs(config_of(name)))


@pytest.mark.slow
@pytest.mark.defaults  # 17 runs of 4 s at the default physics (≈ 4 min on 2 loaded cores)
def test_the_default_studys_drilling_indices_are_as_documented():
    from drillsim.config import ModelParameters, SimulationSettings
    from drillsim.dynamics.simulate import simulate
    from drillsim.model.build import build_model
    from drillsim.pipeline.grids import StudyPlan

    config = config_of(None)
    model = build_model(ModelParameters.from_dict(config["model"]))
    settings = SimulationSettings.from_dict(config["simulation"])
    mse, whirl = [], []
    for cell in StudyPlan.from_config(config).nominal_cells:
        result = simulate(model, cell.V0, cell.Omega, settings, progress=False)
        mse.append(float(result.mechanical_specific_energy[0]) / 1e6)
        whirl.append(abs(float(result.whirl_ratio[0])))
    text = " ".join((REPO / "docs" / "model.md").read_text().split())
    low, high = re.search(r"(\d+(?:\.\d+)?)–(\d+) MPa over the default study's", text).groups()
    assert (round(min(mse), 1), round(max(mse))) == (float(low), int(high))
    assert max(whirl) < 2e-6 and "whirl ratio stays below 2e-6" in text

"""One source of the dependencies: pyproject.toml; the conda environments repeat it exactly.

environment.yml (the user's environment) holds the library's dependencies, the
``workflow`` extra (Snakemake), pytest and pytest-xdist; workflow/envs/drillsim.yaml (every
pipeline job's environment) the library's dependencies and the build backend, no Snakemake. Each
entry, conda or pip-only (under ``pip:``), has pyproject.toml's bound; names compare as
pip compares them (case-insensitive, ``-``, ``_`` and ``.`` alike). Snakemake itself is
an extra: neither ``import drillsim`` nor any of its modules imports it, and ``drillsim
pipeline`` says in one line how to install it when it is missing.
"""

import re
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from drillsim import cli

REPO = Path(__file__).resolve().parents[1]
PROJECT = "drillsim"

#: Entries that name no Python package: conda's interpreter and pip itself.
NOT_PACKAGES = frozenset({"python", "pip"})

REQUIREMENT = re.compile(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*(?:\[([^\]]*)\])?\s*(.*?)\s*$")


@dataclass(frozen=True)
class Environment:
    """What a conda environment file holds of pyproject.toml.

    Attributes
    ----------
    path : str
        The file, relative to the repository.
    extras : tuple of str
        Extras it holds whole, besides ``[project].dependencies``.
    also : tuple of str
        Single packages it holds from elsewhere in pyproject.toml (another extra or
        ``[build-system].requires``), with the bound they have there.
    """

    path: str
    extras: tuple[str, ...] = ()
    also: tuple[str, ...] = ()


ENVIRONMENTS = (
    Environment("environment.yml", extras=("workflow",), also=("pytest", "pytest-xdist")),
    Environment("workflow/envs/drillsim.yaml", also=("setuptools",)),
)


def normalized(name):
    """A package name as pip compares it (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def parse(requirement):
    """(normalized name, extras, bound) of ``name[extras]bound`` (pip or conda spelling).

    The bound loses its spaces and its clauses are sorted: ``>= 1, <2`` is ``<2,>=1``.
    """
    match = REQUIREMENT.match(requirement.split(";")[0])
    if match is None:
        raise ValueError(f"not a requirement: {requirement!r}")
    name, extras, bound = match.groups()
    clauses = sorted(part for part in bound.replace(" ", "").split(",") if part)
    names = tuple(normalized(e.strip()) for e in (extras or "").split(",") if e.strip())
    return normalized(name), names, ",".join(clauses)


def pyproject(path):
    """The parsed pyproject.toml at ``path``."""
    with open(path, "rb") as handle:
        return tomllib.load(handle)


def bounds(requirements, project, seen=()):
    """{name: bound} of a list of requirements; ``drillsim[x]`` brings in the extra x."""
    out = {}
    for requirement in requirements:
        name, extras, bound = parse(requirement)
        if name == PROJECT:
            for extra in extras:
                if extra not in seen:
                    out.update(bounds(optional(project)[extra], project, (*seen, extra)))
        else:
            out[name] = bound
    return out


def optional(project):
    """{normalized extra: requirements} of a parsed pyproject.toml."""
    return {
        normalized(k): v for k, v in project["project"].get("optional-dependencies", {}).items()
    }


def expected(project, environment):
    """{name: bound} that an environment file must hold, from a parsed pyproject.toml."""
    out = bounds(project["project"]["dependencies"], project)
    for extra in environment.extras:
        out.update(bounds(optional(project)[extra], project))
    anywhere = bounds(project["build-system"]["requires"], project)
    for extra in optional(project):
        anywhere.update(bounds(optional(project)[extra], project))
    for name in environment.also:
        out[normalized(name)] = anywhere[normalized(name)]
    return out


def environment_entries(path):
    """({name: bound} of the packages, python's version) of a conda environment file.

    Conda entries and the pip-only ones under ``pip:`` count alike; pip options such as
    ``-e .`` (the project itself) are not packages.
    """
    data = yaml.safe_load(Path(path).read_text())
    entries, python = {}, None
    for item in data["dependencies"]:
        specs = item["pip"] if isinstance(item, dict) else [item]
        for spec in specs:
            if spec.startswith("-"):
                continue
            name, _, bound = parse(spec)
            if name == "python":
                python = re.sub(r"^[<>=!~]+", "", bound)
            elif name not in NOT_PACKAGES:
                if name in entries:
                    raise ValueError(f"{path}: {name} listed twice")
                entries[name] = bound
    return entries, python


def differences(pyproject_path, environment_path, environment):
    """What an environment file lists otherwise than pyproject.toml, one line each."""
    project = pyproject(pyproject_path)
    want = expected(project, environment)
    have, python = environment_entries(environment_path)
    out = []
    for name in sorted(set(want) | set(have)):
        if name not in have:
            out.append(f"{name}: missing (pyproject.toml: {want[name] or 'any version'})")
        elif name not in want:
            out.append(f"{name}: not one of this environment's dependencies in pyproject.toml")
        elif have[name] != want[name]:
            out.append(f"{name}: {have[name] or 'any version'} (pyproject.toml: {want[name]})")
    minimum = project["project"]["requires-python"].removeprefix(">=")
    if python is None or version(python) < version(minimum):
        out.append(f"python: {python} (pyproject.toml: requires-python >={minimum})")
    return out


def version(text):
    """A release number as a tuple of ints: ``8.4.9`` is (8, 4, 9)."""
    return tuple(int(part) for part in text.split("."))


@pytest.mark.parametrize("environment", ENVIRONMENTS, ids=lambda e: e.path)
def test_environment_files_list_the_pyproject_dependencies(environment):
    assert differences(REPO / "pyproject.toml", REPO / environment.path, environment) == []


def test_the_dependency_lists_are_what_we_think():
    # The comparison sees real lists: the library's eight, Snakemake only as an extra.
    project = pyproject(REPO / "pyproject.toml")
    runtime = bounds(project["project"]["dependencies"], project)
    assert len(runtime) == 8 and runtime["netcdf4"] == ">=1.6"
    assert "snakemake" not in runtime
    assert bounds(optional(project)["cluster"], project)["snakemake"] == ">=8.4.9"
    have, python = environment_entries(REPO / "environment.yml")
    assert have["snakemake"] == ">=8.4.9" and python == "3.11"  # snakemake from pip:
    assert "snakemake" not in environment_entries(REPO / "workflow/envs/drillsim.yaml")[0]


def test_environment_yml_uses_conda_forge_only():
    channels = yaml.safe_load((REPO / "environment.yml").read_text())["channels"]
    assert channels == ["conda-forge"]


def test_the_snakefile_requires_the_workflow_extras_snakemake():
    snakefile = (REPO / "Snakefile").read_text()
    required = re.findall(r'^min_version\("([0-9.]+)"\)', snakefile, re.MULTILINE)
    project = pyproject(REPO / "pyproject.toml")
    assert [f">={v}" for v in required] == [
        bounds(optional(project)["workflow"], project)["snakemake"]
    ]


def scratch(tmp_path, source, old, new):
    """A copy of the repository file ``source`` in ``tmp_path`` with ``old`` replaced."""
    text = (REPO / source).read_text()
    assert text.count(old) == 1, (source, old)
    path = tmp_path / Path(source).name
    path.write_text(text.replace(old, new))
    return path


def test_a_changed_bound_is_seen(tmp_path):
    # The comparison can fail: each edit of a scratch copy is one difference.
    user, jobs = ENVIRONMENTS
    toml = REPO / "pyproject.toml"
    env = scratch(tmp_path, user.path, "  - numpy>=1.26\n", "  - numpy>=1.25\n")
    assert differences(toml, env, user) == ["numpy: >=1.25 (pyproject.toml: >=1.26)"]
    # A bound changed in pyproject.toml only, spelled otherwise (pip's netCDF4 is conda's
    # netcdf4): both environments differ.
    edited = scratch(tmp_path, "pyproject.toml", '"netcdf4>=1.6"', '"netCDF4 >= 1.7"')
    for environment in ENVIRONMENTS:
        assert differences(edited, REPO / environment.path, environment) == [
            "netcdf4: >=1.6 (pyproject.toml: >=1.7)"
        ]
    # A pip-only entry counts like a conda one.
    env = scratch(tmp_path, user.path, "      - snakemake>=8.4.9\n", "      - snakemake>=8\n")
    assert differences(toml, env, user) == ["snakemake: >=8 (pyproject.toml: >=8.4.9)"]
    # Snakemake in the jobs' environment, a dependency left out, an old python.
    env = scratch(tmp_path, jobs.path, "  - pyyaml>=6\n", "  - snakemake>=8.4.9\n")
    assert differences(toml, env, jobs) == [
        "pyyaml: missing (pyproject.toml: >=6)",
        "snakemake: not one of this environment's dependencies in pyproject.toml",
    ]
    env = scratch(tmp_path, jobs.path, "  - python=3.11\n", "  - python=3.10\n")
    assert differences(toml, env, jobs) == ["python: 3.10 (pyproject.toml: requires-python >=3.11)"]


def test_requirements_parse_in_either_spelling():
    assert parse("netCDF4 >= 1.6") == ("netcdf4", (), ">=1.6")
    assert parse("Foo_Bar.baz[Workflow, x]>=1,<2") == ("foo-bar-baz", ("workflow", "x"), "<2,>=1")
    assert parse("ruff==0.17.7") == ("ruff", (), "==0.17.7")
    assert parse("pip") == ("pip", (), "")


# ------------------------------------------------------------------------ snakemake, an extra


def test_no_drillsim_module_imports_snakemake():
    # Every module of the package, imported in a fresh interpreter: none brings Snakemake in
    # (`drillsim pipeline` runs it as `python -m snakemake`).
    code = (
        "import importlib, pkgutil, sys, drillsim\n"
        "for module in pkgutil.walk_packages(drillsim.__path__, 'drillsim.'):\n"
        "    importlib.import_module(module.name)\n"
        "print(sum(name.startswith('drillsim') for name in sys.modules))\n"
        "print(sorted({name.split('.')[0] for name in sys.modules if 'snakemake' in name}))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    count, imported = result.stdout.splitlines()
    assert int(count) > 40  # the walk imported the package's modules
    assert imported == "[]"


def test_pipeline_without_snakemake_is_one_line(monkeypatch, capsys):
    # A None entry in sys.modules is how Python marks a module that cannot be imported.
    monkeypatch.setitem(sys.modules, "snakemake", None)

    def no_exec(*args):
        raise AssertionError(f"exec {args}")

    monkeypatch.setattr("os.execv", no_exec)
    status = cli.main(["pipeline", "-n", "--configfile", "config/tiny.yaml"])
    assert status == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (
        "drillsim: error: the pipeline needs Snakemake: pip install 'drillsim[workflow]'\n"
    )

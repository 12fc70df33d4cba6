"""Where a result comes from: fingerprints of configs and of the sources that computed it."""

from __future__ import annotations

import ast
import hashlib
import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from drillsim import __version__
from drillsim.config import ModelParameters


def canonical_json(data: Any) -> str:
    """JSON text with sorted keys and no whitespace: equal data give equal text."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def fingerprint(data: Any) -> str:
    """sha256 (hex) of the canonical JSON of ``data``."""
    return hashlib.sha256(canonical_json(data).encode()).hexdigest()


def config_fingerprint(parameters: ModelParameters) -> str:
    """sha256 (hex) of the canonical JSON of the model parameters."""
    return fingerprint(parameters.to_dict())


def provenance_attrs(parameters: ModelParameters) -> dict[str, str]:
    """Global attributes every drillsim NetCDF file carries (version, fingerprint)."""
    return {
        "Conventions": "CF-1.8",
        "drillsim_version": __version__,
        "config_fingerprint": config_fingerprint(parameters),
    }


#: The module that computes a cell file (``write_cell``, the work of ``drillsim cell``,
#: whose command line module ``drillsim.cli.cell`` only reads the options and prints; the
#: ``model`` job builds the model through modules it imports): its import closure is the
#: "physics". The one name of it: ``tests/test_provenance.py`` checks that it is the
#: module of the function the ``drillsim cell`` command hands its job's config file to.
PHYSICS_ENTRY = "drillsim.uq.montecarlo"

#: Environment variable naming another source directory to fingerprint (tests use it).
SOURCE_DIR_ENV = "DRILLSIM_SOURCE_DIR"

#: Name of the package whose modules are followed.
PACKAGE = "drillsim"


def package_source_dir() -> Path:
    """Directory of the drillsim sources to fingerprint.

    ``$DRILLSIM_SOURCE_DIR`` if set (tests point it at a copy they can edit), otherwise the
    directory of the imported package (``drillsim.__file__``).
    """
    override = os.environ.get(SOURCE_DIR_ENV)
    if override:
        return Path(override)
    from drillsim import __file__ as package_init

    return Path(package_init).resolve().parent


def module_path(module: str, directory: Path) -> Path | None:
    """Source file of ``drillsim.a.b`` under ``directory`` (a module or a package)."""
    parts = module.split(".")[1:]
    candidates = (
        [directory.joinpath(*parts).with_suffix(".py"), directory.joinpath(*parts, "__init__.py")]
        if parts
        else [directory / "__init__.py"]
    )
    return next((path for path in candidates if path.exists()), None)


def imported_modules(path: Path, module: str) -> set[str]:
    """``drillsim`` modules a source file imports anywhere (also inside functions).

    ``from drillsim.a import b`` counts ``drillsim.a`` and, if it is a module,
    ``drillsim.a.b``; relative imports are resolved against ``module``.
    """
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            found.add(origin)
            found.update(f"{origin}.{alias.name}" for alias in node.names)
    return {name for name in found if name == PACKAGE or name.startswith(PACKAGE + ".")}


def import_closure(entries: Iterable[str], directory: Path) -> set[str]:
    """Every ``drillsim`` module reachable by imports from ``entries``, with its parents.

    Importing ``drillsim.a.b`` runs ``drillsim/__init__.py`` and ``drillsim/a/__init__.py``
    too, so parents are part of the closure.
    """
    seen: set[str] = set()
    todo = list(entries)
    while todo:
        module = todo.pop()
        if module in seen:
            continue
        path = module_path(module, directory)
        if path is None:
            continue  # a name imported from a module, not a module
        seen.add(module)
        parts = module.split(".")
        todo.extend(".".join(parts[:k]) for k in range(1, len(parts)))
        todo.extend(imported_modules(path, module))
    return seen


def source_units(modules: Iterable[str], directory: Path) -> list[Path]:
    """Files to hash for ``modules``: whole subpackages, single top-level modules.

    A module of a subpackage (``drillsim.fe.element``) brings every ``*.py`` of that
    subpackage, so a helper added to it or a function moved inside it is seen without a
    list of file names; a top-level module brings its own file. Both bring the data files
    named after them (``drillsim.config`` brings ``config.schema.yaml``: the defaults).
    """
    files: set[Path] = set()
    for module in modules:
        parts = module.split(".")[1:]
        if parts and (directory / parts[0]).is_dir():
            files.update((directory / parts[0]).rglob("*.py"))
        else:
            path = module_path(module, directory)
            if path is not None:
                files.add(path)
        if parts:
            files.update(directory.glob(f"{parts[0]}.*.yaml"))
    return sorted(files)


def source_fingerprint(*entries: str, directory: str | os.PathLike | None = None) -> str:
    """sha256 (hex) of the package sources that the entry modules import.

    Parameters
    ----------
    *entries : str
        Modules a job runs (``drillsim.uq.montecarlo``, ``drillsim.plots``); default
        :data:`PHYSICS_ENTRY`, the physics fingerprint of the model and cell jobs.
    directory : path-like, optional
        Source directory of the package (default :func:`package_source_dir`).

    Returns
    -------
    str
        64 hex digits; changes whenever a file of :func:`source_units` of the
        :func:`import_closure` is edited, added or removed.
    """
    directory = Path(directory) if directory is not None else package_source_dir()
    closure = import_closure(entries or (PHYSICS_ENTRY,), directory)
    digest = hashlib.sha256()
    for path in source_units(closure, directory):
        digest.update(path.relative_to(directory).as_posix().encode() + b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def script_modules(script: str | os.PathLike) -> tuple[str, ...]:
    """The ``drillsim`` modules a pipeline script imports (its fingerprint's entries)."""
    path = Path(script)
    return tuple(sorted(imported_modules(path, "__main__")))


def script_fingerprint(
    script: str | os.PathLike,
    directory: str | os.PathLike | None = None,
) -> str:
    """:func:`source_fingerprint` of what a ``workflow/scripts/*.py`` file imports."""
    return source_fingerprint(*script_modules(script), directory=directory)

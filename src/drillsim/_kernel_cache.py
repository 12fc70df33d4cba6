"""Where numba caches the compiled kernels: one directory per version of their sources.

Numba's ``cache=True`` keys a compiled function by its own source file (path, timestamp)
and signature; it does not notice an edit of a compiled function it calls from another
module. Keying the whole cache directory by a hash of the *kernel sources* makes any edit
of them start from a fresh directory, so stale machine code is never loaded. The kernel
sources are the modules that define compiled functions (``numba.njit``) and every
drillsim module they import, followed through their imports (:func:`kernel_sources`):
editing ``plots/`` or the pipeline compiles nothing.

The base directory is ``$DRILLSIM_KERNEL_CACHE`` if set, else
``$XDG_CACHE_HOME/drillsim/numba`` (``~/.cache/drillsim/numba``); the kernels of a source
tree go to ``<base>/<first 16 hex digits of the hash>``. Must run before any module that
defines a compiled function is imported (``drillsim/__init__.py`` does it).
"""

from __future__ import annotations

import ast
import hashlib
import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def _module_file(module: str, package_dir: Path) -> Path | None:
    parts = module.split(".")[1:]
    if not parts:
        return package_dir / "__init__.py"
    candidate = package_dir.joinpath(*parts)
    for path in (candidate.with_suffix(".py"), candidate / "__init__.py"):
        if path.is_file():
            return path
    return None


def _drillsim_imports(path: Path) -> set[str]:
    """The drillsim modules a source file imports (anywhere in it, also inside functions)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "drillsim")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] == "drillsim":
                found.add(node.module)
                found.update(f"{node.module}.{a.name}" for a in node.names)
    return found


def kernel_sources(package_dir: Path = PACKAGE_DIR) -> list[Path]:
    """The files whose content the compiled kernels depend on (see the module docstring)."""
    todo = [p for p in package_dir.rglob("*.py") if "numba.njit" in p.read_text()]
    seen: set[Path] = set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for module in _drillsim_imports(path):
            target = _module_file(module, package_dir)
            if target is not None and target not in seen:
                todo.append(target)
    return sorted(seen)


def source_hash(package_dir: Path = PACKAGE_DIR) -> str:
    """sha256 of the kernel sources (relative path and content)."""
    digest = hashlib.sha256()
    for path in kernel_sources(package_dir):
        digest.update(path.relative_to(package_dir).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def cache_base() -> Path:
    """The base directory of the kernel caches (see the module docstring)."""
    if os.environ.get("DRILLSIM_KERNEL_CACHE"):
        return Path(os.environ["DRILLSIM_KERNEL_CACHE"])
    xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(xdg) / "drillsim" / "numba"


def is_compiled(directory: str) -> bool:
    """Whether a cache directory already holds the compiled step loop (numba's index file
    of ``integrate_realisation``; building a model compiles other kernels first)."""
    return bool(directory) and any(Path(directory).rglob("*integrate_realisation*.nbi"))


def configure() -> str:
    """Point numba's cache at ``<base>/<source hash>``; returns that directory."""
    import numba

    directory = cache_base() / source_hash()[:16]
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        # Unwritable: numba then compiles in memory (correct, only slower to start).
        return ""
    numba.config.CACHE_DIR = str(directory)
    return str(directory)

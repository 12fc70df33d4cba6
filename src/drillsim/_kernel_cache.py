"""Where numba caches the compiled kernels: one directory per version of the sources.

Numba's ``cache=True`` keys a compiled function by its own source file (path, timestamp)
and signature; it does not notice an edit of a compiled function it calls from another
module. Keying the whole cache directory by a hash of every ``*.py`` file of the package
makes any edit start from a fresh directory, so stale machine code is never loaded.

The base directory is ``$DRILLSIM_KERNEL_CACHE`` if set, else
``$XDG_CACHE_HOME/drillsim/numba`` (``~/.cache/drillsim/numba``); the kernels of a source
tree go to ``<base>/<first 16 hex digits of the hash>``. Must run before any module that
defines a compiled function is imported (``drillsim/__init__.py`` does it).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def source_hash(package_dir: Path = PACKAGE_DIR) -> str:
    """sha256 of every ``*.py`` file under the package (relative path and content)."""
    digest = hashlib.sha256()
    for path in sorted(package_dir.rglob("*.py")):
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

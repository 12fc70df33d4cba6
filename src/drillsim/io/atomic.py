"""Writing files atomically: a reader sees the whole new file, the old one, or none.

Every file drillsim writes (NetCDF datasets, CSV tables, JSON, text, figures) goes
through :func:`atomic_output`: the writer fills a hidden temporary file in the
destination directory, which then replaces the destination in one :func:`os.replace`
(atomic on POSIX, same file system). On any error, or an interrupt, the temporary file
is removed and an existing destination is left untouched. A process killed outright
(SIGKILL, a lost node) cannot remove its temporary file; the next write of the same
destination does (Snakemake never runs two jobs for one output at once).
"""

from __future__ import annotations

import json
import math
import os
import re
import uuid
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np


@contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path to write; rename it over ``path`` if the block succeeds.

    Missing parent directories are created. The temporary name keeps the suffix of
    ``path`` (writers such as matplotlib pick the format from it).

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     target = Path(folder) / "a.txt"
    ...     with atomic_output(target) as temporary:
    ...         _ = temporary.write_text("done")
    ...     print(target.read_text(), sorted(p.name for p in Path(folder).iterdir()))
    done ['a.txt']
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in _stale_temporaries(path):
        stale.unlink(missing_ok=True)  # left by a writer killed outright
    temporary = path.with_name(f".{path.stem}.{uuid.uuid4().hex}.tmp{path.suffix}")
    try:
        yield temporary
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def _stale_temporaries(path: Path) -> list[Path]:
    """Temporary files of :func:`atomic_output` for ``path`` (exactly its name pattern)."""
    pattern = re.compile(
        re.escape(f".{path.stem}.") + "[0-9a-f]{32}" + re.escape(f".tmp{path.suffix}")
    )
    return [p for p in path.parent.iterdir() if pattern.fullmatch(p.name)]


def write_dataset_atomic(dataset, path: str | os.PathLike) -> Path:
    """Write an xarray Dataset to NetCDF-4 atomically (see the module docstring).

    Parameters
    ----------
    dataset : xarray.Dataset
    path : str or path-like
        Destination, conventionally ``*.nc``.

    Returns
    -------
    pathlib.Path
        The destination path.
    """
    with atomic_output(path) as temporary:
        dataset.to_netcdf(temporary, format="NETCDF4", engine="netcdf4")
    return Path(path)


def write_text_atomic(text: str, path: str | os.PathLike) -> Path:
    """Write text to ``path`` atomically."""
    with atomic_output(path) as temporary:
        temporary.write_text(text)
    return Path(path)


def write_json_atomic(data: Any, path: str | os.PathLike) -> Path:
    """Write indented JSON (NaN written as null) atomically."""

    def clean(value):
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, Mapping):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        if isinstance(value, np.generic):
            return clean(value.item())
        return value

    return write_text_atomic(json.dumps(clean(data), indent=2) + "\n", path)

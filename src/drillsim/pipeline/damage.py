"""Damaged cached files and half-replaced products: found and handled in the run that meets them.

Every file the pipeline writes (the model files, the cell and verification runs, the maps,
statistics, convergence, sensitivity and verification datasets) is written atomically
(:mod:`drillsim.io.atomic`), so a damaged one comes from outside: a full disk, a copy cut
short, a file edited by hand. Before Snakemake plans its jobs, the Snakefile checks every
NetCDF file of the study that exists (:func:`damaged_files`: its header opens, which a
truncated HDF5 file fails), names each damaged one on one line, and removes it
(:func:`remove_damaged`) with the products made from it, so that the same run redoes it
and what was made from it (a dry run too: its plan then shows the jobs that redo it). The
rule ``aggregate`` still reads every cell file whole before it writes a map
(:func:`drillsim.pipeline.aggregation.check_cell_file`), and a script that meets a file
damaged past its header fails with one line (:class:`drillsim.pipeline.jobs.job_log`).

The post-processing products (maps, optima, tables, figures, report) are written by several
jobs; a run that fails between them would leave new files beside old ones. On failure the
Snakefile removes the products older than the run when the run rewrote some of them
(:func:`discard_stale_products`): what is left is from this run alone, and the next run
rebuilds the rest.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence


def unreadable_reason(path: str | os.PathLike) -> str | None:
    """Why the NetCDF file at ``path`` cannot be opened, or None when its header reads.

    Opens the file and reads its attributes and variable names only (no data), so that the
    check of a whole study's files is cheap; a truncated or overwritten HDF5 file fails to
    open (its superblock records the end of file).

    Returns
    -------
    str or None
        A short reason, e.g. ``unreadable (NetCDF: HDF error)``; None for a sound file.
    """
    import netCDF4

    if os.path.getsize(path) == 0:
        return "empty file"
    try:
        with netCDF4.Dataset(path) as dataset:
            dataset.ncattrs()
            list(dataset.variables)
    except Exception as exc:  # netCDF4/HDF5 raise OSError, RuntimeError, ...
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return f"unreadable ({text})"
    return None


def damaged_files(paths: Iterable[str | os.PathLike]) -> list[tuple[str, str]]:
    """``(path, reason)`` of every existing file of ``paths`` whose header does not open.

    Missing files are not damaged (they are simply to be computed).
    """
    problems = []
    for path in dict.fromkeys(os.fspath(p) for p in paths):
        if os.path.isfile(path):
            reason = unreadable_reason(path)
            if reason:
                problems.append((path, reason))
    return problems


def remove_damaged(
    groups: Iterable[tuple[Iterable[str | os.PathLike], Iterable[str | os.PathLike]]],
) -> list[str]:
    """Remove the damaged cached files, and what was made from them; one line for each.

    Snakemake does not rebuild a missing intermediate file whose products are up to date:
    with a damaged file, the products made from it are removed too, so that the same run
    remakes them and, to do so, redoes the removed file. A dry run removes them too: a
    damaged file is of no use, and the plan then shows the jobs that redo it.

    Parameters
    ----------
    groups : iterable of (paths, products)
        The cached files to check (those that do not exist are skipped) and the products
        made from them (e.g. the cell files and the maps).

    Returns
    -------
    list of str
        One message per damaged file, e.g. ``drillsim: damaged results/tiny/model/model.nc
        (unreadable (NetCDF: HDF error)): removed, to be redone``.
    """
    messages = []
    for paths, products in groups:
        damaged = damaged_files(paths)
        for path, reason in damaged:
            os.remove(path)
            messages.append(f"drillsim: damaged {path} ({reason}): removed, to be redone")
        if damaged:
            for product in products:
                if os.path.isfile(product):
                    os.remove(product)
    return messages


def discard_stale_products(products: Sequence[str | os.PathLike], started: float) -> list[str]:
    """After a failed run: remove the products older than the run if it rewrote some.

    Parameters
    ----------
    products : sequence of path
        The study's post-processing outputs (maps, optima, tables, figures, report).
    started : float
        When the run started (``time.time()``, s).

    Returns
    -------
    list of str
        The removed files (empty when the run rewrote none of the products, so that the
        old set stands whole, or all of those that exist).
    """
    existing = [os.fspath(p) for p in dict.fromkeys(products) if os.path.isfile(p)]
    new = [p for p in existing if os.path.getmtime(p) >= started]
    if not new:
        return []
    stale = [p for p in existing if os.path.getmtime(p) < started]
    for path in stale:
        os.remove(path)
    return stale

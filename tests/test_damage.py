"""Damaged cached files and half-replaced products (drillsim.pipeline.damage; issue 20)."""

import os
import time

import numpy as np
import xarray as xr

from drillsim.pipeline import damage


def write_netcdf(path):
    xr.Dataset({"rop": ("t", np.linspace(0.0, 1.0, 2000))}, attrs={"what": "a cell"}).to_netcdf(
        path, engine="netcdf4"
    )
    return path


def test_a_sound_file_passes_and_a_missing_one_is_not_damaged(tmp_path):
    sound = write_netcdf(tmp_path / "sound.nc")
    assert damage.unreadable_reason(sound) is None
    assert damage.damaged_files([sound, tmp_path / "absent.nc"]) == []


def test_truncated_and_empty_files_are_named_and_removed_with_their_products(tmp_path):
    cut = write_netcdf(tmp_path / "cut.nc")
    data = cut.read_bytes()
    cut.write_bytes(data[: len(data) // 2])  # a copy cut short
    empty = tmp_path / "empty.nc"
    empty.write_bytes(b"")
    sound = write_netcdf(tmp_path / "sound.nc")
    maps, other = tmp_path / "maps.nc", tmp_path / "other.nc"
    maps.write_text("made from the cells")
    other.write_text("made from sound files only")
    messages = damage.remove_damaged(
        [([cut, empty, sound, cut], [maps]), ([sound], [other])]  # a path listed twice: once
    )
    assert len(messages) == 2
    assert messages[0].startswith(f"drillsim: damaged {cut} (unreadable (")
    assert messages[0].endswith("): removed, to be redone")
    assert messages[1] == f"drillsim: damaged {empty} (empty file): removed, to be redone"
    assert not cut.exists() and not empty.exists() and sound.exists()
    assert not maps.exists() and other.exists()


def test_a_failed_run_leaves_no_stale_product_beside_a_new_one(tmp_path):
    old, new, absent = tmp_path / "optima.json", tmp_path / "maps.nc", tmp_path / "fig.png"
    old.write_text("{}")
    new.write_text("new")
    started = time.time()
    os.utime(old, (started - 60, started - 60))  # from an earlier run
    os.utime(new, (started + 1, started + 1))  # rewritten by this run
    assert damage.discard_stale_products([old, new, absent], started) == [str(old)]
    assert not old.exists() and new.exists()


def test_a_failed_run_that_rewrote_nothing_keeps_the_old_set(tmp_path):
    products = [tmp_path / "optima.json", tmp_path / "maps.nc"]
    started = time.time()
    for path in products:
        path.write_text("old")
        os.utime(path, (started - 60, started - 60))
    assert damage.discard_stale_products(products, started) == []
    assert all(path.exists() for path in products)

"""drillsim.uq.montecarlo: blocks of realisations and the cell job (``drillsim cell``)."""

import pytest
import xarray as xr

from drillsim.cli.cell import cell_command
from drillsim.config import ModelParameters
from drillsim.io import provenance
from drillsim.units import M_PER_H, RPM
from drillsim.uq import montecarlo


def test_blocks_cover_the_realisations_once_in_order():
    size, n = 4, 10
    blocks = [
        list(montecarlo.block_realizations(k, size, n)) for k in range(montecarlo.n_blocks(n, size))
    ]
    assert blocks == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9]]


def test_raising_n_realizations_keeps_every_full_block():
    for k in range(2):
        assert montecarlo.block_realizations(k, 4, 8) == montecarlo.block_realizations(k, 4, 128)
    with pytest.raises(ValueError, match="block"):
        montecarlo.block_realizations(2, 4, 8)


def test_parse_realizations():
    assert montecarlo.parse_realizations("4:8") == range(4, 8)
    for bad in ("4", "8:4", "a:b", "-1:2"):
        with pytest.raises(ValueError, match="--realizations"):
            montecarlo.parse_realizations(bad)


def test_cell_command_writes_a_nominal_cell(tiny_run):
    out = tiny_run / "nominal.nc"
    message = cell_command(
        str(tiny_run / "config.yaml"), str(tiny_run / "model.nc"), "25m/h", "50rpm", out=str(out)
    )
    assert message.startswith(f"wrote {out}")
    with xr.open_dataset(out) as ds:
        assert float(ds["V0"]) == 25 * M_PER_H and float(ds["Omega"]) == 50 * RPM
        assert ds.sizes["realization"] == 1 and "bit_velocity" in ds
        assert ds["alpha_br"].values.tolist() == [ModelParameters().bit_rock.alpha]
        assert ds.attrs["source_fingerprint"] == provenance.source_fingerprint()


def test_a_realisation_is_the_same_in_any_block_layout(tiny_run):
    config, model = str(tiny_run / "config.yaml"), str(tiny_run / "model.nc")
    cell_command(config, model, "25m/h", "50rpm", out=str(tiny_run / "b1.nc"), block=1)
    cell_command(config, model, "25m/h", "50rpm", out=str(tiny_run / "r3.nc"), realizations="3:4")
    with xr.open_dataset(tiny_run / "b1.nc") as block, xr.open_dataset(tiny_run / "r3.nc") as one:
        assert block["realization"].values.tolist() == [2, 3]
        assert "time" not in block.dims  # monte_carlo.time_series is false
        for name in ("alpha_br", "gamma_br", "mu_br", "rop", "max_von_mises"):
            assert float(block[name].sel(realization=3)) == float(one[name].sel(realization=3))
        assert block.attrs["realization_range"] == "2:4"


def test_cell_command_rejects_a_block_beyond_the_study(tiny_run):
    with pytest.raises(ValueError, match="block"):
        cell_command(
            str(tiny_run / "config.yaml"),
            str(tiny_run / "model.nc"),
            "25m/h",
            "50rpm",
            out=str(tiny_run / "x.nc"),
            block=2,
        )
    assert not (tiny_run / "x.nc").exists()

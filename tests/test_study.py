"""Unit tests of drillsim.pipeline: grids and cell labels, blocks, config checks, aggregation."""

import dataclasses
import json
import shutil
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import xarray as xr
import yaml

from drillsim.config import (
    ConfigError,
    ModelParameters,
    SimulationSettings,
    coerce_numeric_strings,
    describe_validation_error,
)
from drillsim.io import atomic, provenance
from drillsim.pipeline import aggregation, checks, convergence, grids, jobs, tables
from drillsim.pipeline.grids import Cell, StudyPlan
from drillsim.units import M_PER_H, RPM
from drillsim.uq import montecarlo

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def window(v0=(10.0, 40.0), omega=(45.0, 70.0), n_v0=3, n_omega=3):
    return {"V0_m_per_h": list(v0), "Omega_rpm": list(omega), "n_V0": n_v0, "n_Omega": n_omega}


def config(**study_overrides):
    section = {
        "efficiency_window": window((10, 30), (45, 60)),
        "rop_window": window(),
        "p_risk": 0.1,
    }
    section.update(study_overrides)
    return {"study": section, "monte_carlo": {"n_realizations": 10, "block_size": 4}}


# ------------------------------------------------------------------------ cells and grids


def test_labels_are_stable_three_decimal_strings():
    assert grids.format_grid_value(25) == "25.000"
    assert grids.format_grid_value(80 / 7) == "11.429"
    assert grids.format_grid_value(24.99999999) == "25.000"
    cell = Cell(10 + 20 / 14, 45 + 15 / 11)
    assert cell.directory == "V0~11.429/Omega~46.364"
    cells = grids.cells_dir(grids.results_dir("tiny"))
    assert grids.nominal_path(cell, cells) == "results/tiny/cells/V0~11.429/Omega~46.364/nominal.nc"
    assert (
        grids.block_path(cell, 3, cells) == "results/tiny/cells/V0~11.429/Omega~46.364/block~3.nc"
    )


def test_a_study_lives_in_results_under_its_name():
    # study.name, else the stem of the last config file given (README "Studies").
    assert grids.study_name({"study": {"name": None}}, ["config/tiny.yaml"]) == "tiny"
    assert grids.study_name({"study": {"name": "paper-128"}}, ["config/paper.yaml"]) == "paper-128"
    plan = StudyPlan.from_config(config())
    assert plan.results_dir == "results/config" and plan.cells_dir == "results/config/cells"
    named = config()
    named["study"]["name"] = "wide"
    assert StudyPlan.from_config(named).results_dir == "results/wide"


def test_cell_si_values_come_from_the_label():
    cell = Cell.from_labels("25.000", "50.000")
    assert cell == Cell(25.0000001, 49.9999999)
    assert cell.V0 == 25.0 * M_PER_H
    assert cell.Omega == 50.0 * RPM
    assert cell.wildcards == {"V0": "25.000", "Omega": "50.000"}


def test_grid_values_include_both_edges_and_match_the_paper_steps():
    assert grids.grid_values(10, 40, 13, "k.V0_m_per_h") == tuple(10 + 2.5 * i for i in range(13))
    efficiency = grids.grid_values(10, 30, 15, "k.V0_m_per_h")
    assert efficiency[0] == 10 and efficiency[-1] == 30 and efficiency[1] == 11.429
    assert grids.grid_values(20, 20, 1, "k.V0_m_per_h") == (20.0,)


@pytest.mark.parametrize(
    "lo, hi, n, message",
    [
        (40, 10, 3, "study.rop_window.V0_m_per_h: inverted window"),
        (10, 40, 1, "study.rop_window.n_V0: must be >= 2"),
        (20, 20, 3, "study.rop_window.n_V0: must be 1"),
        (10, 10.001, 5, "study.rop_window.n_V0: 5 points"),
        (0.0004, 10, 3, "study.rop_window.V0_m_per_h: edges must be > 0"),
    ],
)
def test_bad_grids_name_the_key(lo, hi, n, message):
    with pytest.raises(ConfigError, match=message.replace("[", r"\[")):
        grids.grid_values(lo, hi, n, "study.rop_window.V0_m_per_h")


def test_windows_share_the_cells_they_have_in_common():
    plan = StudyPlan.from_config(config())
    efficiency, rop = set(plan.efficiency_window.cells), set(plan.rop_window.cells)
    assert efficiency & rop == {Cell(10, 45)}
    assert len(plan.nominal_cells) == 9 + 9 - 1
    assert plan.stochastic_cells == plan.rop_window.cells
    assert list(plan.nominal_cells) == sorted(plan.nominal_cells)


def test_paper_grids_have_the_expected_size():
    paper = yaml.safe_load((REPO / "config" / "paper.yaml").read_text())
    plan = StudyPlan.from_config({**paper, "study": {**paper["study"], "p_risk": 0.1}})
    assert len(plan.efficiency_window.cells) == 15 * 12
    assert len(plan.rop_window.cells) == 13 * 11
    # Shared: V0 in {10, 20, 30} m/h x Omega in {45, 60} rpm.
    assert len(plan.nominal_cells) == 180 + 143 - 6
    assert plan.n_blocks == 8


def test_unknown_colormap_is_named():
    repository = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    repository["plots"]["colormap"] = "viridiss"
    with pytest.raises(
        ConfigError, match=r"plots.colormap: unknown matplotlib colormap 'viridiss'"
    ):
        checks.check_config(repository)


def test_inverted_omega_window_is_named():
    with pytest.raises(ConfigError, match=r"study.efficiency_window.Omega_rpm: inverted"):
        StudyPlan.from_config(config(efficiency_window=window((10, 30), (60, 45))))


def test_convergence_cells_must_be_on_the_rop_grid():
    assert StudyPlan.from_config(config(convergence_cells=[[25, 57.5]])).convergence_cells == (
        Cell(25, 57.5),
    )
    with pytest.raises(ConfigError, match="study.convergence_cells: .*not a cell"):
        StudyPlan.from_config(config(convergence_cells=[[26, 57.5]]))


def test_uts_defaults_to_the_model_value():
    assert StudyPlan.from_config(config()).uts == ModelParameters().ultimate_tensile_strength
    assert StudyPlan.from_config(config(uts_pa=600e6)).uts == 600e6


# ------------------------------------------------------------------------ blocks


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


def test_block_job_config_does_not_depend_on_the_number_of_realisations():
    base = {
        "simulation": {"t_final": 0.1},
        "monte_carlo": {"n_realizations": 8, "block_size": 4},
        "uncertainty": {
            "alpha": {"mean": 400.0, "dispersion": 0.005},
            "gamma": {"mean": 3e4, "dispersion": 0.01},
            "mu": {"mean": 0.4, "dispersion": 0.005},
            "seed": 1,
            "design": "random",
        },
    }
    more = json.loads(json.dumps(base))
    more["monte_carlo"]["n_realizations"] = 256
    assert jobs.block_job_config(base) == jobs.block_job_config(more)
    lhs = json.loads(json.dumps(base))
    lhs["uncertainty"]["design"] = "lhs"
    assert jobs.block_job_config(lhs)["monte_carlo"]["n_realizations"] == 8


def test_job_config_text_round_trips_through_yaml():
    data = {
        "simulation": SimulationSettings(tolerance=1e-6, time_step=2e-4).to_dict(),
        "model": ModelParameters().to_dict(),
    }
    text = jobs.job_config_text(data)
    assert "\n" not in text
    assert yaml.safe_load(text) == json.loads(json.dumps(data))


def test_parse_realizations():
    assert montecarlo.parse_realizations("4:8") == range(4, 8)
    for bad in ("4", "8:4", "a:b", "-1:2"):
        with pytest.raises(ValueError, match="--realizations"):
            montecarlo.parse_realizations(bad)


# ------------------------------------------------------------------------ schema, checks


def schema_defaults(node):
    """Nested dict of the schema's default values (objects recursively)."""
    out = {}
    for name, sub in node.get("properties", {}).items():
        if sub.get("type") == "object" and "properties" in sub:
            out[name] = schema_defaults(sub)
        elif "default" in sub:
            out[name] = sub["default"]
    return out


def test_schema_defaults_mirror_the_library_defaults():
    schema = yaml.safe_load(SCHEMA.read_text())
    defaults = schema_defaults(schema)
    assert defaults["model"] == ModelParameters().to_dict()
    assert set(defaults["simulation"]) == {f.name for f in dataclasses.fields(SimulationSettings)}


def test_repository_configs_pass_the_schema_and_the_checks():
    schema = yaml.safe_load(SCHEMA.read_text())
    validator = jsonschema.Draft202012Validator(schema)
    base = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for name in ("config", "tiny", "paper", "paper_coarse", "wide"):
        merged = json.loads(json.dumps(base))
        _update(merged, yaml.safe_load((REPO / "config" / f"{name}.yaml").read_text()))
        validator.validate(merged)
        plan = checks.check_config(merged)
        assert plan.nominal_cells


def _update(target, source):
    for key, value in source.items():
        if isinstance(value, dict) and isinstance(target.get(key), dict):
            _update(target[key], value)
        else:
            target[key] = value


@pytest.mark.parametrize(
    "instance, expected",
    [
        ({"study": {"p_risk": "high"}}, "study.p_risk: 'high' is not of type 'number'"),
        ({"study": {"colour": 1}}, "study.colour: unknown key"),
        ({"model": {"n_elements": 0}}, "model.n_elements: 0 is less than the minimum of 4"),
        ({"plots": {"dpi": 1.5}}, "plots.dpi: 1.5 is not of type 'integer'"),
    ],
)
def test_validation_errors_name_the_key(instance, expected):
    schema = yaml.safe_load(SCHEMA.read_text())
    error = jsonschema.exceptions.best_match(
        jsonschema.Draft202012Validator(schema).iter_errors(instance)
    )
    assert describe_validation_error(error).startswith(expected)


@pytest.fixture
def source_copy(tmp_path):
    """An editable copy of the package sources."""
    copy = tmp_path / "drillsim"
    shutil.copytree(
        provenance.package_source_dir(), copy, ignore=shutil.ignore_patterns("__pycache__")
    )
    return copy


def test_physics_fingerprint_follows_the_imports_of_the_cell_job(source_copy):
    before = provenance.source_fingerprint(directory=source_copy)
    optimize = REPO / "workflow" / "scripts" / "optimize.py"
    tables_before = provenance.script_fingerprint(optimize, directory=source_copy)
    for name in (
        "plots/maps.py",
        "cli.py",
        "report.py",
        "pipeline/tables.py",
        "analysis/optima.py",
    ):
        (source_copy / name).write_text((source_copy / name).read_text() + "\n# edited\n")
    assert provenance.source_fingerprint(directory=source_copy) == before
    assert provenance.script_fingerprint(optimize, directory=source_copy) != tables_before
    # a callee two imports away, and a new file in an imported subpackage
    contact = source_copy / "mechanics" / "contact.py"
    contact.write_text(contact.read_text() + "\n# edited\n")
    edited = provenance.source_fingerprint(directory=source_copy)
    assert edited != before
    (source_copy / "mechanics" / "helper.py").write_text("x = 1\n")
    added = provenance.source_fingerprint(directory=source_copy)
    assert added != edited
    # the schema holds the defaults: part of the physics
    schema = source_copy / "config.schema.yaml"
    schema.write_text(schema.read_text() + "\n# edited\n")
    assert provenance.source_fingerprint(directory=source_copy) != added


def test_physics_closure_is_the_simulation_layers(source_copy):
    closure = provenance.import_closure([provenance.PHYSICS_ENTRY], source_copy)
    layers = {name.split(".")[1] for name in closure if name.count(".")}
    assert layers == {
        "_kernel_cache",
        "config",
        "units",
        "quantities",
        "fe",
        "mechanics",
        "model",
        "io",
        "dynamics",
        "uq",
    }


def test_the_physics_entry_is_the_module_drillsim_cell_hands_its_job_to(tmp_path):
    # The function the command line calls with the job's config file, found by watching
    # the calls out of the CLI (a module drillsim.cli or a package of that name) during a
    # `drillsim cell` whose config file cannot be read: its module is the physics entry.
    import sys

    from drillsim import cli

    job = tmp_path / "job.yaml"
    job.write_text("model: [not yaml\n")
    model = tmp_path / "model.nc"
    model.write_bytes(b"")
    handed = set()

    def from_cli(frame):
        name = frame.f_globals.get("__name__", "") if frame is not None else ""
        return name == "drillsim.cli" or name.startswith("drillsim.cli.")

    def watch(frame, event, arg):
        module = frame.f_globals.get("__name__", "")
        if event == "call" and module.startswith("drillsim.") and not from_cli(frame):
            if from_cli(frame.f_back) and str(job) in frame.f_locals.values():
                handed.add(module)

    argv = ["cell", str(job), "--model", str(model), "--V0", "25m/h", "--Omega", "50rpm"]
    sys.setprofile(watch)
    try:
        status = cli.main([*argv, "--out", str(tmp_path / "cell.nc")])
    finally:
        sys.setprofile(None)
    assert status == 2  # the config error, after the hand-over
    assert handed == {provenance.PHYSICS_ENTRY}


def test_source_fingerprint_follows_the_environment(source_copy, monkeypatch):
    monkeypatch.setenv(provenance.SOURCE_DIR_ENV, str(source_copy))
    assert provenance.package_source_dir() == source_copy
    assert provenance.source_fingerprint() == provenance.source_fingerprint(directory=source_copy)


# ------------------------------------------------------------------------ aggregation


def synthetic_cell(cell, realizations, rop_m_per_h, stress=300e6, status=0):
    """A cell file as drillsim.io.files.simulation_dataset writes it (scalars only)."""
    n = len(realizations)

    def per(value, units):
        return ("realization", np.full(n, value, dtype=float), {"units": units, "long_name": "x"})

    ds = xr.Dataset(
        {
            "rop": per(rop_m_per_h * M_PER_H, "m s-1"),
            "efficiency": per(0.1, "1"),
            "max_von_mises": per(stress, "Pa"),
            "status": ("realization", np.full(n, status, np.int8), {"units": "1"}),
            "failure_reason": ("realization", np.array([""] * n, dtype=object)),
            "alpha_br": per(400.0, "s m-1"),
            "gamma_br": per(3e4, "N"),
            "mu_br": per(0.4, "1"),
            "bit_velocity": (("realization", "time"), np.zeros((n, 3))),
        },
        coords={
            "realization": ("realization", np.asarray(realizations)),
            "time": ("time", np.arange(3.0)),
            "V0": ((), cell.V0, {"units": "m s-1"}),
            "Omega": ((), cell.Omega, {"units": "rad s-1"}),
        },
        attrs={"config_fingerprint": "abc", "drillsim_version": "0"},
    )
    return ds


def rop_of(cell):
    """Synthetic rop (m/h) = V0 + Omega/10, largest at the top right corner."""
    return cell.V0_m_per_h + cell.Omega_rpm / 10


@pytest.fixture
def written_cells(tmp_path):
    plan = StudyPlan.from_config(
        config(
            rop_window=window(n_v0=2, n_omega=2), efficiency_window=window((10, 30), (45, 60), 2, 2)
        )
    )
    nominal = {}
    for cell in plan.nominal_cells:
        path = tmp_path / grids.nominal_path(cell, plan.cells_dir)
        path.parent.mkdir(parents=True)
        stress = 700e6 if cell == Cell(40, 70) else 300e6  # the corner breaks the string
        synthetic_cell(cell, [0], rop_of(cell), stress=stress).to_netcdf(path)
        nominal[cell] = path
    blocks = []
    for cell in plan.stochastic_cells:
        for k in range(plan.n_blocks):
            indices = list(plan.block_realizations(k))
            path = tmp_path / grids.block_path(cell, k, plan.cells_dir)
            synthetic_cell(cell, indices, rop_of(cell)).to_netcdf(path)
            blocks.append(path)
    return plan, nominal, blocks


def test_deterministic_map_joins_both_windows_and_flags_unsimulated_cells(written_cells):
    plan, nominal, _ = written_cells
    det = aggregation.deterministic_map(
        nominal, plan.efficiency_window.cells, plan.rop_window.cells, plan.uts
    )
    assert det["V0_m_per_h"].values.tolist() == [10, 30, 40]
    assert det["Omega_rpm"].values.tolist() == [45, 60, 70]
    status = det["status"].sel(V0=Cell(40, 60).V0, Omega=Cell(40, 60).Omega)
    assert int(status) == aggregation.STATUS_NOT_SIMULATED
    assert int(det["in_rop_window"].sum()) == 4 and int(det["in_efficiency_window"].sum()) == 4
    for name in ("rop", "efficiency", "max_von_mises", "stress_margin", "status"):
        assert "units" in det[name].attrs, name
    rop = aggregation.window_map(det, plan.rop_window.cells)
    assert rop.sizes == {"V0": 2, "Omega": 2}
    np.testing.assert_allclose(rop["rop"].values / M_PER_H, [[14.5, 17.0], [44.5, 47.0]])


def test_stochastic_map_stacks_blocks_by_realisation(written_cells, tmp_path):
    plan, _, blocks = written_cells
    stochastic = aggregation.stochastic_map(reversed(blocks))
    assert dict(stochastic.sizes) == {"V0": 2, "Omega": 2, "realization": 10}
    assert stochastic["realization"].values.tolist() == list(range(10))
    assert "bit_velocity" not in stochastic
    stats = aggregation.statistics_map(stochastic, plan.uts)
    assert stats["n_realizations"].values.tolist() == [[10, 10], [10, 10]]
    assert stats["mean_rop"].attrs["units"] == "m s-1"
    path = tmp_path / "stats.nc"
    stats.to_netcdf(path)
    assert xr.open_dataset(path)["p_constraint"].shape == (2, 2)


def test_optima_respect_the_stress_limit(written_cells, tmp_path):
    plan, nominal, blocks = written_cells
    det = aggregation.deterministic_map(
        nominal, plan.efficiency_window.cells, plan.rop_window.cells, plan.uts
    )
    stats = aggregation.statistics_map(aggregation.stochastic_map(blocks), plan.uts)
    optima = tables.find_optima(det, stats, plan)
    deterministic = optima["deterministic_rop_optimum"]
    assert (deterministic["V0_m_per_h"], deterministic["Omega_rpm"]) == (40, 45)  # (40, 70) breaks
    robust = optima["robust_rop_optimum"]
    assert (robust["optimum"]["V0_m_per_h"], robust["optimum"]["Omega_rpm"]) == (40, 70)
    assert optima["efficiency_optimum"]["feasible"]
    rows = tables.optima_rows(optima)
    assert [r["optimum"] for r in rows] == [
        "efficiency_optimum",
        "deterministic_rop_optimum",
        "robust_rop_optimum",
    ]
    comparison = tables.comparison_rows(optima)
    assert len(comparison) == 9
    tables.write_table(rows, tables.OPTIMA_FIELDS, tmp_path / "o.csv", tmp_path / "o.md")
    assert (tmp_path / "o.md").read_text().count("\n") == 2 + len(rows)
    atomic.write_json_atomic(optima, tmp_path / "o.json")
    assert json.loads((tmp_path / "o.json").read_text())["settings"]["p_risk"] == 0.1


def test_convergence_at_the_robust_optimum_and_configured_cells(written_cells):
    plan, _, blocks = written_cells
    stochastic = aggregation.stochastic_map(blocks)
    optima = {
        "robust_rop_optimum": {"feasible": True, "optimum": {"V0_m_per_h": 40.0, "Omega_rpm": 70.0}}
    }
    cells = convergence.convergence_cells(
        dataclasses.replace(plan, convergence_cells=(Cell(10, 45), Cell(40, 70))), optima
    )
    assert cells == [(Cell(40, 70), "robust_optimum"), (Cell(10, 45), "configured")]
    dataset, verdicts = convergence.convergence_study(stochastic, cells)
    assert dataset["conv"].shape == (2, 10)
    np.testing.assert_allclose(dataset["conv"].values[0] / M_PER_H, 47.0)
    assert all(v["converged"] for v in verdicts)
    assert len(convergence.convergence_table(dataset)) == 20


def test_convergence_counts_failures_as_the_statistics_do(written_cells):
    # A NaN efficiency makes a realisation failed for the statistics: the convergence
    # curve must leave it out too; a cell where every realisation failed gives an empty,
    # "not converged" verdict instead of stopping the job.
    plan, _, blocks = written_cells
    stochastic = aggregation.stochastic_map(blocks).load()
    i = int(np.flatnonzero(np.isclose(stochastic["V0"].values, 40 * M_PER_H))[0])
    j = int(np.flatnonzero(np.isclose(stochastic["Omega"].values, 70 * RPM))[0])
    stochastic["efficiency"].values[i, j, 0] = np.nan
    k = int(np.flatnonzero(np.isclose(stochastic["Omega"].values, 45 * RPM))[0])
    m = int(np.flatnonzero(np.isclose(stochastic["V0"].values, 10 * M_PER_H))[0])
    stochastic["status"].values[m, k, :] = 1
    cells = [(Cell(40, 70), "robust_optimum"), (Cell(10, 45), "configured")]
    _, verdicts = convergence.convergence_study(stochastic, cells)
    assert verdicts[0]["n_excluded"] == 1
    assert verdicts[0]["n_realizations"] == stochastic.sizes["realization"] - 1
    assert verdicts[1]["n_realizations"] == 0 and not verdicts[1]["converged"]
    assert np.isnan(verdicts[1]["mean_rop_m_per_h"])


# ------------------------------------------------------------------------ running cells


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A 40-element model file and a config of 0.01 s runs."""
    from drillsim.io.files import save_model
    from drillsim.model.build import build_model

    root = tmp_path_factory.mktemp("cells")
    model = build_model(
        ModelParameters.from_dict({"n_elements": 40, "reduced_basis": {"n_modes": 12}})
    )
    save_model(model, root / "model.nc")
    config = {
        "simulation": {"t_final": 0.01, "time_step": 2.0e-4, "output_stride": 10},
        "uncertainty": {
            "alpha": {"mean": 400.0, "dispersion": 0.05},
            "gamma": {"mean": 3.0e4, "dispersion": 0.05},
            "mu": {"mean": 0.4, "dispersion": 0.05},
            "seed": 7,
            "design": "random",
        },
        "monte_carlo": {"n_realizations": 4, "block_size": 2},
    }
    (root / "config.yaml").write_text(yaml.safe_dump(config))
    return root


def test_cell_command_writes_a_nominal_cell(tiny_run):
    out = tiny_run / "nominal.nc"
    message = montecarlo.cell_command(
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
    montecarlo.cell_command(config, model, "25m/h", "50rpm", out=str(tiny_run / "b1.nc"), block=1)
    montecarlo.cell_command(
        config, model, "25m/h", "50rpm", out=str(tiny_run / "r3.nc"), realizations="3:4"
    )
    with xr.open_dataset(tiny_run / "b1.nc") as block, xr.open_dataset(tiny_run / "r3.nc") as one:
        assert block["realization"].values.tolist() == [2, 3]
        assert "time" not in block.dims  # monte_carlo.time_series is false
        for name in ("alpha_br", "gamma_br", "mu_br", "rop", "max_von_mises"):
            assert float(block[name].sel(realization=3)) == float(one[name].sel(realization=3))
        assert block.attrs["realization_range"] == "2:4"


def test_cell_command_rejects_a_block_beyond_the_study(tiny_run):
    with pytest.raises(ValueError, match="block"):
        montecarlo.cell_command(
            str(tiny_run / "config.yaml"),
            str(tiny_run / "model.nc"),
            "25m/h",
            "50rpm",
            out=str(tiny_run / "x.nc"),
            block=2,
        )
    assert not (tiny_run / "x.nc").exists()


# ------------------------------------------------------------------------ messages


@pytest.mark.parametrize(
    "text, number",
    [
        ("2e-4", 2e-4),
        ("1E10", 1e10),
        ("+3.5", 3.5),
        ("nan", None),
        ("inf", None),
        ("two", None),
        ("2e-4s", None),
    ],
)
def test_numbers_written_as_strings_follow_the_library_rule(text, number):
    # The schema side (drillsim.config.coerce_numeric_strings) and the library loader
    # (drillsim.config) accept the same strings: float() reads them as a finite number.
    schema = yaml.safe_load(SCHEMA.read_text())
    config = {
        "simulation": {"time_step": text},
        "plots": {"time_history_cell": [text, "7"]},
        "model": {"n_elements": "40"},
    }
    converted = coerce_numeric_strings(config, schema)
    assert config["model"]["n_elements"] == "40"  # integers are never read from text
    if number is None:
        assert config["simulation"]["time_step"] == text and "simulation.time_step" not in converted
        with pytest.raises(ConfigError, match="simulation.time_step"):
            SimulationSettings.from_dict({"time_step": text})
    else:
        assert config["simulation"]["time_step"] == number
        assert config["plots"]["time_history_cell"] == [number, 7.0]
        assert (
            SimulationSettings.from_dict({"time_step": text, "t_final": 1.0e11}).time_step == number
        )


def test_speed_warnings_beyond_drilling_practice():
    assert checks.speed_warning(40.0, 70.0) == []
    (line,) = checks.speed_warning(360000.0, 70.0, ("--V0", "--Omega"))
    assert line.startswith("--V0 = 360000 m/h is far outside drilling practice (<= 200 m/h)")
    assert checks.config_warnings(config(rop_window=window(omega=(45.0, 400.0))))[0].startswith(
        "study.rop_window.Omega_rpm: upper edge = 400 rpm is far outside"
    )


# ------------------------------------------------------------------------ damaged cell files


@pytest.fixture(scope="module")
def real_cells(tiny_run):
    """A nominal file and block 0 (realisations 0, 1) written by `drillsim cell`."""
    config, model = str(tiny_run / "config.yaml"), str(tiny_run / "model.nc")
    montecarlo.cell_command(config, model, "25m/h", "50rpm", out=str(tiny_run / "n.nc"))
    montecarlo.cell_command(config, model, "25m/h", "50rpm", out=str(tiny_run / "b0.nc"), block=0)
    return tiny_run / "n.nc", tiny_run / "b0.nc"


def test_a_finished_cell_file_passes_the_check(real_cells):
    nominal, block = real_cells
    cell = Cell(25, 50)
    assert aggregation.check_cell_file(nominal, cell) is None
    assert aggregation.check_cell_file(block, cell, range(0, 2)) is None


def test_a_truncated_cell_file_is_unreadable(real_cells, tmp_path):
    nominal, _ = real_cells
    cut = tmp_path / "cut.nc"
    cut.write_bytes(nominal.read_bytes()[: nominal.stat().st_size // 2])
    reason = aggregation.check_cell_file(cut, Cell(25, 50))
    assert reason.startswith("unreadable (") and "\n" not in reason
    empty = tmp_path / "empty.nc"
    empty.write_bytes(b"")
    assert aggregation.check_cell_file(empty, Cell(25, 50)).startswith("unreadable (")
    assert aggregation.check_cell_file(tmp_path / "absent.nc", Cell(25, 50)) == "missing"


def test_a_cell_file_of_another_cell_or_block_is_named(real_cells, tmp_path):
    nominal, block = real_cells
    assert "not the" in aggregation.check_cell_file(nominal, Cell(25, 60))
    assert (
        aggregation.check_cell_file(block, Cell(25, 50), range(2, 4))
        == "holds realisations [0, 1], expected [2, 3]"
    )
    with xr.open_dataset(nominal) as ds:
        stripped = ds.load()
    del stripped.attrs["source_fingerprint"]
    stripped.to_netcdf(tmp_path / "stripped.nc")
    assert aggregation.check_cell_file(tmp_path / "stripped.nc", Cell(25, 50)) == (
        "provenance attribute source_fingerprint missing (not a finished drillsim cell file)"
    )


def test_check_cell_files_lists_every_damaged_file_of_the_plan(tmp_path):
    plan = StudyPlan.from_config(
        config(
            rop_window=window(n_v0=2, n_omega=2), efficiency_window=window((10, 30), (45, 60), 2, 2)
        )
    )
    root = str(tmp_path)
    problems = aggregation.check_cell_files(plan, root=root)
    assert len(problems) == len(plan.nominal_cells) + len(plan.stochastic_cells) * plan.n_blocks
    assert {reason for _, reason in problems} == {"missing"}
    assert problems[0][0] == grids.nominal_path(plan.nominal_cells[0], root)


# ------------------------------------------------------------------------ job resources


def test_simulation_estimates_follow_the_measured_costs():
    paper = {"simulation": {"t_final": 10.0}, "model": {}}
    # Measured (BENCHMARKS.md): 1.25-1.5 s/s per realisation at rest with the third wave's
    # defaults (127 vectors, tolerance 2.5e-8); the estimate may be conservative, never below.
    assert 15 <= jobs.simulation_seconds(paper, batch=1) <= 40
    assert 16 * 15 <= jobs.simulation_seconds(paper, batch=16) <= 16 * 40
    straight = {"simulation": {"t_final": 10.0}, "model": {"initial_state": "straight"}}
    assert jobs.simulation_seconds(straight, 1) >= 26
    literal = {
        "simulation": {"t_final": 10.0},
        "model": {"initial_state": "straight", "strain_measure": "literal"},
    }
    assert jobs.simulation_seconds(literal, 1) >= 300  # 120-300 s measured, loaded machine
    finer = {
        "simulation": {"t_final": 10.0, "step_control": "fixed", "time_step": 1.0e-4},
        "model": {"n_elements": 1000},
    }
    assert jobs.simulation_seconds(finer, 1) == pytest.approx(4 * jobs.simulation_seconds(paper, 1))


def test_runtime_has_a_start_up_budget_and_grows_with_the_attempt():
    assert jobs.runtime_minutes(0.0) == 1
    assert jobs.runtime_minutes(300.0) == 16  # (60 + 3 x 300) s
    assert jobs.runtime_minutes(300.0, attempt=2) == 32
    with pytest.raises(ValueError, match="attempt"):
        jobs.runtime_minutes(1.0, attempt=0)

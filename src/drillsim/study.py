"""The study behind the Snakemake pipeline: grids, cells, blocks, aggregation, optima.

This module is the library side of ``Snakefile`` / ``workflow/rules/*.smk``: the rules stay
thin and call the functions here (through ``drillsim cell`` and ``workflow/scripts/*.py``).

Grid cells and their paths
    An operating point (V0, Ω) is a :class:`Cell`, identified by V0 in m/h and Ω in rpm
    rounded to :data:`CELL_DECIMALS` decimals and written with exactly that many
    (``V0~25.000/Omega~57.500``). The label is the cell: its SI values are computed from
    the label, so the same point reached from two windows (or from an edited window) is the
    same file, and adding a grid point adds only that cell's jobs.

Blocks of realisations
    Realisation ``i`` of the bit-rock parameters is drawn on its own
    (:func:`drillsim.uncertainty.sample_realisations`), so it is identical in every cell
    (common random numbers) and whatever the number of realisations or the block size.
    Block ``k`` holds realisations ``k * block_size`` … ``(k + 1) * block_size − 1`` (the
    last block may be shorter, see :func:`block_realizations`).

Fingerprints
    :func:`source_fingerprint` hashes the physics source files of the installed package so
    that the pipeline can rerun the model and every cell when the physics changes
    (Snakemake's ``code`` trigger sees only a rule's own text).

Everything is SI inside (m, s, rad, Pa); m/h and rpm appear only in cell labels, config
windows and the reported fields whose names say so (``*_m_per_h``, ``*_rpm``).
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .config import ConfigError, ModelParameters, SimulationSettings
from .io import canonical_json, fingerprint
from .units import M_PER_H, RPM

#: Decimals of V0 (m/h) and Ω (rpm) in cell labels: the resolution of every grid.
CELL_DECIMALS = 3

#: Where the per-cell simulation files live, relative to the working directory.
CELLS_DIR = "results/cells"

#: ``status`` of a cell of the union map that no window asked to simulate.
STATUS_NOT_SIMULATED = -1

#: Modules of the package whose source does not change simulation results (command line,
#: post-processing and figures); every other ``*.py`` of the package is "physics".
NON_PHYSICS_MODULES: tuple[str, ...] = ("__main__.py", "cli.py", "plots.py", "study.py",
                                        "analysis.py", "statistics.py", "sensitivity.py",
                                        "report.py")

#: Modules whose source changes the aggregated maps, optima and convergence tables.
ANALYSIS_MODULES: tuple[str, ...] = ("study.py", "analysis.py", "statistics.py")

#: Modules whose source changes the sensitivity map (rule ``sensitivity``).
SENSITIVITY_MODULES: tuple[str, ...] = ("sensitivity.py", "study.py", "analysis.py")

#: Environment variable naming another source directory to fingerprint (tests use it).
SOURCE_DIR_ENV = "DRILLSIM_SOURCE_DIR"

#: Per-realisation scalar variables of a cell file that the aggregated maps keep.
SCALAR_VARIABLES: tuple[str, ...] = (
    "rop", "efficiency", "max_von_mises", "max_von_mises_x", "max_von_mises_t",
    "mean_bit_velocity", "off_rock_fraction", "status", "failure_reason",
    "alpha_br", "gamma_br", "mu_br", "energy_residual", "work_input",
)


# ------------------------------------------------------------------------ fingerprints


def package_source_dir() -> Path:
    """Directory of the drillsim sources to fingerprint.

    ``$DRILLSIM_SOURCE_DIR`` if set (tests point it at a copy they can edit), otherwise the
    directory of the imported package (``drillsim.__file__``).
    """
    override = os.environ.get(SOURCE_DIR_ENV)
    if override:
        return Path(override)
    from . import __file__ as package_init

    return Path(package_init).resolve().parent


def source_fingerprint(directory: str | os.PathLike | None = None,
                       include: Sequence[str] | None = None,
                       exclude: Sequence[str] = NON_PHYSICS_MODULES) -> str:
    """sha256 (hex) over the names and contents of the package's source files.

    Parameters
    ----------
    directory : path-like, optional
        Source directory (default :func:`package_source_dir`).
    include : sequence of str, optional
        File names to hash; default every ``*.py`` of the directory not in ``exclude``.
    exclude : sequence of str
        File names left out when ``include`` is None (default
        :data:`NON_PHYSICS_MODULES`, so that the result is the physics fingerprint).

    Returns
    -------
    str
        64 hex digits; changes whenever a hashed file is edited, added or removed.
    """
    directory = Path(directory) if directory is not None else package_source_dir()
    if include is None:
        names = sorted(p.name for p in directory.glob("*.py") if p.name not in set(exclude))
    else:
        names = sorted(include)
    digest = hashlib.sha256()
    for name in names:
        path = directory / name
        digest.update(name.encode() + b"\0")
        digest.update(path.read_bytes() if path.exists() else b"<missing>")
        digest.update(b"\0")
    return digest.hexdigest()


# ------------------------------------------------------------------------ cells, grids


def format_grid_value(value: float) -> str:
    """The stable label of a V0 (m/h) or Ω (rpm) value: :data:`CELL_DECIMALS` decimals.

    >>> format_grid_value(25), format_grid_value(80 / 7)
    ('25.000', '11.429')
    """
    text = f"{round(float(value), CELL_DECIMALS):.{CELL_DECIMALS}f}"
    return "0.000" if text == "-0.000" else text


def grid_values(lo: float, hi: float, n: int, key: str) -> tuple[float, ...]:
    """``n`` equally spaced values from ``lo`` to ``hi`` at the label resolution.

    Parameters
    ----------
    lo, hi : float
        Edges of the window (m/h or rpm), both included.
    n : int
        Number of values: ≥ 2 when ``lo < hi``, exactly 1 when ``lo == hi``.
    key : str
        Config key named in error messages, e.g. ``study.rop_window.V0_m_per_h``.

    Returns
    -------
    tuple of float
        The values, each equal to ``float(format_grid_value(v))``.

    Raises
    ------
    ConfigError
        Inverted window (``lo > hi``), wrong ``n``, or points closer than the label
        resolution.
    """
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ConfigError(f"{key}: edges must be finite numbers, got [{lo}, {hi}]")
    if lo > hi:
        raise ConfigError(f"{key}: inverted window, lower edge {lo} > upper edge {hi}")
    if lo <= 0 or float(format_grid_value(lo)) <= 0:
        raise ConfigError(f"{key}: edges must be > 0 (at the {10.0 ** -CELL_DECIMALS:g} "
                          f"resolution of the cell labels), got [{lo}, {hi}]")
    count_key = key.rsplit(".", 1)[0] + (".n_V0" if key.endswith("V0_m_per_h") else ".n_Omega")
    if lo == hi:
        if n != 1:
            raise ConfigError(f"{count_key}: must be 1 when the window is a single value "
                              f"({lo}), got {n}")
        return (float(format_grid_value(lo)),)
    if n < 2:
        raise ConfigError(f"{count_key}: must be >= 2 for the window [{lo}, {hi}], got {n}")
    values = tuple(float(format_grid_value(lo + i * (hi - lo) / (n - 1))) for i in range(n))
    if len(set(values)) != n:
        raise ConfigError(f"{count_key}: {n} points on [{lo}, {hi}] are closer than the "
                          f"{10.0 ** -CELL_DECIMALS:g} resolution of the cell labels")
    return values


@dataclass(frozen=True, order=True)
class Cell:
    """One operating point of the grid, identified by its labels.

    Attributes
    ----------
    V0_m_per_h : float
        Imposed axial velocity in m/h, rounded to :data:`CELL_DECIMALS` decimals.
    Omega_rpm : float
        Imposed rotation speed in rpm, rounded likewise.
    """

    V0_m_per_h: float
    Omega_rpm: float

    def __post_init__(self):
        object.__setattr__(self, "V0_m_per_h", float(format_grid_value(self.V0_m_per_h)))
        object.__setattr__(self, "Omega_rpm", float(format_grid_value(self.Omega_rpm)))

    @classmethod
    def from_labels(cls, V0: str, Omega: str) -> "Cell":
        """The cell of the wildcard values ``V0`` (m/h) and ``Omega`` (rpm)."""
        return cls(float(V0), float(Omega))

    @property
    def V0_label(self) -> str:
        return format_grid_value(self.V0_m_per_h)

    @property
    def Omega_label(self) -> str:
        return format_grid_value(self.Omega_rpm)

    @property
    def V0(self) -> float:
        """Imposed axial velocity, m/s."""
        return self.V0_m_per_h * M_PER_H

    @property
    def Omega(self) -> float:
        """Imposed rotation speed, rad/s."""
        return self.Omega_rpm * RPM

    @property
    def wildcards(self) -> dict[str, str]:
        """``{"V0": "25.000", "Omega": "57.500"}``, the rule wildcards of the cell."""
        return {"V0": self.V0_label, "Omega": self.Omega_label}

    @property
    def directory(self) -> str:
        """``V0~25.000/Omega~57.500``: the cell's directory below :data:`CELLS_DIR`."""
        return f"V0~{self.V0_label}/Omega~{self.Omega_label}"

    def __str__(self) -> str:
        return f"({self.V0_label} m/h, {self.Omega_label} rpm)"


def nominal_path(cell: Cell, root: str = CELLS_DIR) -> str:
    """Path of the nominal simulation of ``cell``."""
    return f"{root}/{cell.directory}/nominal.nc"


def block_path(cell: Cell, block: int, root: str = CELLS_DIR) -> str:
    """Path of block ``block`` of realisations of ``cell``."""
    return f"{root}/{cell.directory}/block~{block}.nc"


def n_blocks(n_realizations: int, block_size: int) -> int:
    """Number of blocks ⌈n_realizations / block_size⌉."""
    if n_realizations < 1 or block_size < 1:
        raise ValueError(f"n_realizations and block_size: must be >= 1, got "
                         f"{n_realizations}, {block_size}")
    return -(-n_realizations // block_size)


def block_realizations(block: int, block_size: int, n_realizations: int) -> range:
    """Realisation indices of block ``block``: ``block·size`` … up to ``n_realizations``.

    Every block but the last is full; the last one holds the remainder. Raising
    ``n_realizations`` to a multiple of ``block_size`` therefore leaves every existing full
    block unchanged (a shorter last block grows, and is rerun).

    >>> list(block_realizations(1, 4, 10)), list(block_realizations(2, 4, 10))
    ([4, 5, 6, 7], [8, 9])
    """
    if not 0 <= block < n_blocks(n_realizations, block_size):
        raise ValueError(f"block: must be in [0, {n_blocks(n_realizations, block_size)}), "
                         f"got {block}")
    start = block * block_size
    return range(start, min(start + block_size, n_realizations))


def parse_realizations(text: str) -> range:
    """Read ``START:STOP`` (STOP excluded) as a range of realisation indices."""
    try:
        start, stop = (int(part) for part in text.split(":"))
    except ValueError:
        raise ValueError(f"--realizations: expected START:STOP (integers), got {text!r}") from None
    if not 0 <= start < stop:
        raise ValueError(f"--realizations: need 0 <= START < STOP, got {text!r}")
    return range(start, stop)


@dataclass(frozen=True)
class Window:
    """A rectangular operating window and its structured grid (config ``study.*_window``).

    Attributes
    ----------
    key : str
        Config key, e.g. ``study.rop_window``.
    V0_m_per_h, Omega_rpm : tuple of float
        Grid values in m/h and rpm (labels' values, ascending).
    """

    key: str
    V0_m_per_h: tuple[float, ...]
    Omega_rpm: tuple[float, ...]

    @classmethod
    def from_config(cls, section: Mapping[str, Any], key: str) -> "Window":
        """Build from ``{V0_m_per_h: [lo, hi], Omega_rpm: [lo, hi], n_V0, n_Omega}``."""
        if not isinstance(section, Mapping):
            raise ConfigError(f"{key}: must be a mapping, got {type(section).__name__}")
        values = {}
        for axis, count in (("V0_m_per_h", "n_V0"), ("Omega_rpm", "n_Omega")):
            edges = section.get(axis)
            if not isinstance(edges, Sequence) or len(edges) != 2 or isinstance(edges, str):
                raise ConfigError(f"{key}.{axis}: must be a list [lo, hi], got {edges!r}")
            n = section.get(count)
            if isinstance(n, bool) or not isinstance(n, int):
                raise ConfigError(f"{key}.{count}: must be an integer, got {n!r}")
            values[axis] = grid_values(float(edges[0]), float(edges[1]), n, f"{key}.{axis}")
        return cls(key=key, **values)

    @property
    def cells(self) -> tuple[Cell, ...]:
        """Every (V0, Ω) cell of the grid, V0-major."""
        return tuple(Cell(v, w) for v in self.V0_m_per_h for w in self.Omega_rpm)

    @property
    def V0(self) -> np.ndarray:
        """Grid V0 values, m/s."""
        return np.array([Cell(v, self.Omega_rpm[0]).V0 for v in self.V0_m_per_h])

    @property
    def Omega(self) -> np.ndarray:
        """Grid Ω values, rad/s."""
        return np.array([Cell(self.V0_m_per_h[0], w).Omega for w in self.Omega_rpm])


@dataclass(frozen=True)
class StudyPlan:
    """What the pipeline computes, from the ``study`` and ``monte_carlo`` config sections.

    Attributes
    ----------
    efficiency_window, rop_window : Window
        The efficiency grid (nominal runs only) and the rate-of-penetration grid
        (nominal runs and Monte Carlo).
    n_realizations, block_size : int
        Monte Carlo size and realisations per job.
    uts : float
        Ultimate tensile strength used by the constraint, Pa (``study.uts_pa`` or the
        model's).
    p_risk : float
        Accepted risk of the robust problem.
    confidence : float
        Level of the Monte Carlo intervals.
    efficiency_stress_limit : bool
        Whether the efficiency optimum is searched among cells meeting the stress limit.
    convergence_cells : tuple of Cell
        Cells of the rop grid whose Monte Carlo convergence is reported (plus the robust
        optimum, always).
    convergence_rel_tol : float
        Tolerance of the convergence verdict.
    """

    efficiency_window: Window
    rop_window: Window
    n_realizations: int
    block_size: int
    uts: float
    p_risk: float
    confidence: float
    efficiency_stress_limit: bool
    convergence_cells: tuple[Cell, ...]
    convergence_rel_tol: float

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> "StudyPlan":
        """Build and check the plan; errors are :class:`ConfigError` naming the key."""
        study = dict(config.get("study") or {})
        monte_carlo = dict(config.get("monte_carlo") or {})
        efficiency = Window.from_config(study.get("efficiency_window"), "study.efficiency_window")
        rop = Window.from_config(study.get("rop_window"), "study.rop_window")
        uts = study.get("uts_pa")
        if uts is None:
            uts = ModelParameters.from_dict(config.get("model")).ultimate_tensile_strength
        if not (isinstance(uts, (int, float)) and math.isfinite(uts) and uts > 0):
            raise ConfigError(f"study.uts_pa: must be a stress > 0 Pa, got {uts!r}")
        p_risk = study.get("p_risk", 0.10)
        if not 0.0 < p_risk < 1.0:
            raise ConfigError(f"study.p_risk: must be in (0, 1), got {p_risk}")
        confidence = study.get("confidence", 0.95)
        if not 0.0 < confidence < 1.0:
            raise ConfigError(f"study.confidence: must be in (0, 1), got {confidence}")
        n_realizations = monte_carlo.get("n_realizations", 128)
        block_size = monte_carlo.get("block_size", 16)
        for name, value in (("n_realizations", n_realizations), ("block_size", block_size)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"monte_carlo.{name}: must be an integer >= 1, got {value!r}")
        convergence_cells = []
        on_rop_grid = set(rop.cells)
        for entry in study.get("convergence_cells") or []:
            if not (isinstance(entry, Sequence) and len(entry) == 2):
                raise ConfigError(f"study.convergence_cells: each entry must be [V0 m/h, "
                                  f"Omega rpm], got {entry!r}")
            cell = Cell(float(entry[0]), float(entry[1]))
            if cell not in on_rop_grid:
                raise ConfigError(
                    f"study.convergence_cells: {cell} is not a cell of study.rop_window "
                    f"(V0 in {list(rop.V0_m_per_h)} m/h, Omega in {list(rop.Omega_rpm)} rpm)")
            if cell not in convergence_cells:
                convergence_cells.append(cell)
        rel_tol = study.get("convergence_rel_tol", 0.01)
        if not rel_tol > 0:
            raise ConfigError(f"study.convergence_rel_tol: must be > 0, got {rel_tol}")
        return cls(efficiency_window=efficiency, rop_window=rop,
                   n_realizations=int(n_realizations), block_size=int(block_size),
                   uts=float(uts), p_risk=float(p_risk), confidence=float(confidence),
                   efficiency_stress_limit=bool(study.get("efficiency_stress_limit", False)),
                   convergence_cells=tuple(convergence_cells),
                   convergence_rel_tol=float(rel_tol))

    @property
    def nominal_cells(self) -> tuple[Cell, ...]:
        """Union of the two grids' cells (each simulated once), sorted."""
        return tuple(sorted(set(self.efficiency_window.cells) | set(self.rop_window.cells)))

    @property
    def stochastic_cells(self) -> tuple[Cell, ...]:
        """Cells of the Monte Carlo study: the rop grid."""
        return self.rop_window.cells

    @property
    def n_blocks(self) -> int:
        return n_blocks(self.n_realizations, self.block_size)

    def block_realizations(self, block: int) -> range:
        return block_realizations(block, self.block_size, self.n_realizations)


def check_config(config: Mapping[str, Any]) -> StudyPlan:
    """Check every section of a (schema-validated) config beyond what the schema can say.

    Builds :class:`~drillsim.config.ModelParameters`,
    :class:`~drillsim.config.SimulationSettings`,
    :class:`~drillsim.uncertainty.UncertaintyStudy` and the :class:`StudyPlan`, so that
    cross-field rules (e.g. R_bh > R_ext, an inverted window, a Beta law without a
    density) fail before any job starts.

    Returns
    -------
    StudyPlan

    Raises
    ------
    ConfigError
        One line naming the key.
    """
    from .uncertainty import UncertaintyStudy

    ModelParameters.from_dict(config.get("model"))
    SimulationSettings.from_dict(config.get("simulation"))
    try:
        UncertaintyStudy.from_config(config.get("uncertainty") or {})
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    plan = StudyPlan.from_config(config)
    from .sensitivity import SensitivitySettings

    try:
        SensitivitySettings.from_config(config.get("sensitivity"))
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    choice = (config.get("plots") or {}).get("time_history_cell", "deterministic_optimum")
    if choice != "deterministic_optimum":
        if not (isinstance(choice, Sequence) and len(choice) == 2):
            raise ConfigError(f"plots.time_history_cell: must be deterministic_optimum or "
                              f"[V0 m/h, Omega rpm], got {choice!r}")
        cell = Cell(float(choice[0]), float(choice[1]))
        if cell not in plan.nominal_cells:
            raise ConfigError(f"plots.time_history_cell: {cell} is not a cell of "
                              "study.efficiency_window or study.rop_window")
    colormap = (config.get("plots") or {}).get("colormap")
    if colormap is not None:
        import matplotlib

        if colormap not in matplotlib.colormaps:
            raise ConfigError(f"plots.colormap: unknown matplotlib colormap {colormap!r}")
    return plan


#: Edges of the windows of drilling practice: beyond them a warning (README, "Messages").
#: Rates of penetration of horizontal wells are a few to ~100 m/h (a drive speed V0 above
#: 200 m/h is outside practice); top drives turn at 40-250 rpm (300 rpm is above any).
PRACTICE_LIMITS: dict[str, float] = {"V0_m_per_h": 200.0, "Omega_rpm": 300.0}


def speed_warning(V0_m_per_h: float | None = None, Omega_rpm: float | None = None,
                  names: tuple[str, str] = ("V0", "Omega")) -> list[str]:
    """Warnings for speeds far outside the windows of drilling practice.

    Parameters
    ----------
    V0_m_per_h, Omega_rpm : float, optional
        Imposed axial velocity (m/h) and rotation speed (rpm).
    names : (str, str)
        How to name each speed in the message (an option or a config key).

    Returns
    -------
    list of str
        One line per speed beyond :data:`PRACTICE_LIMITS` (empty when both are inside).
        The model still runs, but e.g. the efficiency can exceed 1 (at V0 = 100 m/s the
        initial kinetic energy of the string is counted as drilling work: 2.87).
    """
    warnings = []
    for value, key, unit, name in ((V0_m_per_h, "V0_m_per_h", "m/h", names[0]),
                                   (Omega_rpm, "Omega_rpm", "rpm", names[1])):
        if value is not None and value > PRACTICE_LIMITS[key]:
            warnings.append(
                f"{name} = {value:g} {unit} is far outside drilling practice "
                f"(<= {PRACTICE_LIMITS[key]:g} {unit}); the model runs but its rop, "
                "efficiency (it can exceed 1) and stress are not meaningful there")
    return warnings


def config_warnings(config: Mapping[str, Any]) -> list[str]:
    """Warnings (not errors) about a checked config: nominal law, far-out windows."""
    warnings = []
    mismatch = nominal_mismatch(config)
    if mismatch:
        warnings.append(mismatch)
    for key in ("efficiency_window", "rop_window"):
        section = (config.get("study") or {}).get(key) or {}
        try:
            v0 = max(float(v) for v in section.get("V0_m_per_h", [0.0]))
            omega = max(float(v) for v in section.get("Omega_rpm", [0.0]))
        except (TypeError, ValueError):
            continue
        warnings += speed_warning(v0, omega, (f"study.{key}.V0_m_per_h: upper edge",
                                              f"study.{key}.Omega_rpm: upper edge"))
    return warnings


def coerce_numeric_strings(config: dict, schema: Mapping[str, Any]) -> list[str]:
    """Read numbers written as strings where the schema expects a number, in place.

    YAML 1.1 (PyYAML) reads ``2e-4`` or ``1e10`` (no dot, or no sign in the exponent) as
    strings. The rule, the same as :mod:`drillsim.config`'s loader: where the schema
    expects a ``number``, a string that Python's ``float()`` reads as a finite number
    becomes that number; any other string is left for the schema to refuse. Integers
    are never read from strings.

    Parameters
    ----------
    config : dict
        The merged config (modified in place).
    schema : mapping
        The JSON schema (``workflow/schemas/config.schema.yaml``); ``$ref`` to
        ``#/$defs/...`` are followed.

    Returns
    -------
    list of str
        The dotted keys that were converted.
    """
    converted: list[str] = []

    def resolve(node):
        while isinstance(node, Mapping) and "$ref" in node:
            ref = node["$ref"]
            if not ref.startswith("#/"):
                return node
            target = schema
            for part in ref[2:].split("/"):
                target = target[part]
            node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
        return node

    def expects_number(node) -> bool:
        kinds = node.get("type")
        kinds = [kinds] if isinstance(kinds, str) else list(kinds or [])
        return "number" in kinds and "string" not in kinds

    def visit(value, node, key):
        node = resolve(node)
        if not isinstance(node, Mapping):
            return value
        if isinstance(value, str) and expects_number(node):
            try:
                number = float(value)
            except ValueError:
                return value
            if math.isfinite(number):
                converted.append(key)
                return number
            return value
        if isinstance(value, dict):
            properties = node.get("properties") or {}
            for name in list(value):
                if name in properties:
                    value[name] = visit(value[name], properties[name], f"{key}.{name}" if key else name)
        elif isinstance(value, list):
            items = node.get("items")
            if items is not None:
                for index, item in enumerate(value):
                    value[index] = visit(item, items, key)
        for branch in node.get("oneOf", []) + node.get("anyOf", []):
            branch = resolve(branch)
            if isinstance(value, list) and "items" in branch:
                value = visit(value, branch, key)
        return value

    visit(config, schema, "")
    return converted


def relative_path(path: str | os.PathLike) -> str:
    """``path`` relative to the working directory when it lies below it, else as given."""
    resolved = Path(path).resolve()
    try:
        return str(resolved.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def config_error_exit(message: str, status: int = 1):
    """Print ``message`` as one line on stderr and exit (a Snakefile's config error).

    Raising inside a Snakefile makes Snakemake print a ``WorkflowError`` header and
    traceback lines around the message; exiting during parsing prints the line alone.
    """
    import sys

    print(str(message).strip().splitlines()[0] if str(message).strip() else "invalid config",
          file=sys.stderr)
    sys.stderr.flush()
    raise SystemExit(status)


def nominal_mismatch(config: Mapping[str, Any]) -> str | None:
    """A warning when the nominal bit-rock law is not the mean of the random one.

    The paper's deterministic study uses the means of the random parameters; the nominal
    runs here use ``model.bit_rock``. Returns None when they agree.
    """
    nominal = ModelParameters.from_dict(config.get("model")).bit_rock
    uncertainty = config.get("uncertainty") or {}
    differ = [name for name in ("alpha", "gamma", "mu")
              if name in uncertainty and not math.isclose(
                  float(uncertainty[name]["mean"]), getattr(nominal, name), rel_tol=1e-12)]
    if not differ:
        return None
    return ("model.bit_rock differs from the means in uncertainty for "
            + ", ".join(differ) + ": the nominal runs use model.bit_rock")


def describe_validation_error(error) -> str:
    """One line naming the config key of a :class:`jsonschema.ValidationError`.

    ``study.p_risk: 1.5 is greater than the maximum of 1``; for an unknown key
    ``study.colour: unknown key (additional properties are not allowed)``.
    """
    path = ".".join(str(part) for part in error.absolute_path)
    if error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
        allowed = set((error.schema or {}).get("properties", {}))
        unknown = sorted(set(error.instance) - allowed)
        if unknown:
            key = f"{path}.{unknown[0]}" if path else str(unknown[0])
            expected = ", ".join(sorted(allowed))
            return f"{key}: unknown key (expected one of: {expected})"
    return f"{path or 'config'}: {error.message}"


class job_log:
    """Context manager sending stdout and stderr of a script job to its log file.

    An exception is written to the log with its traceback, then re-raised so that the job
    fails (Snakemake names the log in its error message). :meth:`notice` writes a line to
    the log and to the job's own stderr (the terminal of a local run), for what the user
    must see without opening the log.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)

    def __enter__(self):
        import sys

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._handle = open(self.path, "w", buffering=1)
        self._saved = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = self._handle
        return self

    def notice(self, message: str) -> None:
        """``drillsim: <message>`` in the log and on the job's stderr."""
        line = f"drillsim: {message}"
        print(line, file=self._handle)
        print(line, file=self._saved[1], flush=True)

    def __exit__(self, kind, value, tb):
        import sys
        import traceback

        if kind is not None:
            traceback.print_exception(kind, value, tb, file=self._handle)
        sys.stdout, sys.stderr = self._saved
        self._handle.close()
        return False


# ------------------------------------------------------------------------ configs of jobs


def model_section(config: Mapping[str, Any]) -> dict[str, Any]:
    """The complete, normalised ``model`` section (every key, defaults filled in)."""
    return ModelParameters.from_dict(config.get("model")).to_dict()


def simulation_section(config: Mapping[str, Any]) -> dict[str, Any]:
    """The complete, normalised ``simulation`` section."""
    return SimulationSettings.from_dict(config.get("simulation")).to_dict()


def uncertainty_section(config: Mapping[str, Any]) -> dict[str, Any]:
    """The ``uncertainty`` section with exactly the keys UncertaintyStudy.from_config takes."""
    section = config.get("uncertainty") or {}
    keys = ("alpha", "gamma", "mu", "seed", "design")
    return {key: section[key] for key in keys if key in section}


def nominal_job_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """What a nominal cell run depends on besides the model file: the simulation settings."""
    return {"simulation": simulation_section(config)}


def block_job_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """What a block of realisations depends on besides the model file and its indices.

    The simulation settings, the laws, seed and design, and whether time series are kept;
    *not* the number of realisations or the block size (so that raising
    ``monte_carlo.n_realizations`` leaves existing blocks untouched), except for the
    ``lhs`` design, whose point ``i`` depends on the design size.
    """
    uncertainty = uncertainty_section(config)
    monte_carlo = config.get("monte_carlo") or {}
    job = {"simulation": simulation_section(config), "uncertainty": uncertainty,
           "monte_carlo": {"time_series": bool(monte_carlo.get("time_series", False))}}
    if uncertainty.get("design") == "lhs":
        job["monte_carlo"]["n_realizations"] = int(monte_carlo.get("n_realizations", 128))
    return job


# ------------------------------------------------------------------------ job configs


def job_config_text(data: Mapping[str, Any]) -> str:
    """One-line YAML of a job's config (sorted keys): piped to ``drillsim cell /dev/stdin``.

    YAML rather than JSON because PyYAML reads JSON's ``1e-06`` as a string; its own
    dump (``1.0e-06``) reads back as the same float.
    """
    import yaml

    return yaml.safe_dump(_plain(data), sort_keys=True, default_flow_style=True,
                          width=math.inf).strip()


def _plain(value):
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


# ------------------------------------------------------------------------ job resources

#: Wall time per simulated second of one realisation on one core, s/s, by start (500
#: elements, 53 basis vectors, adaptive integrator; BENCHMARKS.md "Nonlinear dynamics":
#: 0.59-0.86 s/s resting on the wall, 2.6 s/s released straight, with its impacts), rounded up.
REGIME_SECONDS = {"static": 1.0, "straight": 3.0}

#: Factor for the literal shear strains of eq. 1 (docs/reproduction.md: 120-300 s per 10 s
#: run on a loaded machine, against 15-60 s with the objective strains).
LITERAL_STRAIN_FACTOR = 10.0

#: Start-up budget of every job, s: interpreter, imports, numba cache load or compile (≈ 5 s
#: cold), and on a cluster the job's own Snakemake start (≈ 5–10 s, BENCHMARKS.md "Cluster").
JOB_STARTUP_SECONDS = 60.0

#: Safety factor on the estimated simulation time (step halvings, a busy node).
RUNTIME_MARGIN = 3.0

#: Memory per job at the first attempt, MB (measured peak RSS, BENCHMARKS.md "Cluster":
#: ≈ 250 MB for the model job and 230–285 MB for a cell job of up to 16 realisations with
#: time series, 500 elements; 271 MB for aggregating the paper-size study's 1461 cell
#: files). About 3.5x the peaks; retries double it.
JOB_MEMORY_MB = {"model": 1000, "cell": 1000, "aggregate": 1000, "post": 1000}

#: Time limit of the jobs that do not simulate, at the first attempt, minutes (measured:
#: model ≈ 2 s at 500 elements; aggregate of the paper-size study ≈ 70 s with the check of
#: every cell file, on a busy node: BENCHMARKS.md "Cluster").
FIXED_RUNTIME_MINUTES = {"model": 5, "aggregate": 10, "post": 5}


def simulation_seconds(config: Mapping[str, Any], batch: int) -> float:
    """Estimated wall time (s) of simulating ``batch`` realisations of one cell, one core.

    ``t_final`` × ``batch`` × :data:`REGIME_SECONDS` of the start (× :data:`LITERAL_STRAIN_FACTOR`
    with the literal strains), scaled up (never down) with the element count over 500 and
    the number of modes over 49, and with a fixed step (``step_control: fixed``) finer than
    2e-4 s: conservative for all (BENCHMARKS.md).
    """
    settings = SimulationSettings.from_dict(config.get("simulation"))
    parameters = ModelParameters.from_dict(config.get("model"))
    per_second = REGIME_SECONDS[parameters.initial_state]
    if parameters.strain_measure == "literal":
        per_second *= LITERAL_STRAIN_FACTOR
    scale = (max(1.0, parameters.n_elements / 500)
             * max(1.0, parameters.reduced_basis.n_modes / 49))
    if settings.step_control == "fixed":
        scale *= max(1.0, 2.0e-4 / settings.time_step)
    return settings.t_final * per_second * batch * scale


def runtime_minutes(seconds: float, attempt: int = 1) -> int:
    """A job's time limit in whole minutes: start-up plus a margin on ``seconds``, times the
    attempt number (a job killed at its limit gets twice as long on its second attempt)."""
    if attempt < 1:
        raise ValueError(f"attempt: must be >= 1, got {attempt}")
    return int(math.ceil((JOB_STARTUP_SECONDS + RUNTIME_MARGIN * seconds) / 60.0)) * attempt


# ------------------------------------------------------------------------ aggregation


def _open(path) -> "xr.Dataset":
    import xarray as xr

    with xr.open_dataset(path, engine="netcdf4") as opened:
        return opened.load()


#: Global attributes of every cell file (:func:`drillsim.cells.run_cell`); blocks also
#: carry :data:`BLOCK_ATTRIBUTES`. A file without them is not a finished drillsim cell file.
CELL_ATTRIBUTES: tuple[str, ...] = ("Conventions", "drillsim_version", "config_fingerprint",
                                    "simulation_settings", "source_fingerprint", "bit_rock")
BLOCK_ATTRIBUTES: tuple[str, ...] = ("uncertainty", "realization_range")

#: Variables the maps need from every cell file.
REQUIRED_VARIABLES: tuple[str, ...] = ("rop", "efficiency", "max_von_mises", "status")


def check_cell_file(path: str | os.PathLike, cell: Cell,
                    realizations: range | None = None) -> str | None:
    """Why the cell file ``path`` cannot be aggregated, or None when it can.

    Opens the file and reads every variable (a truncated or overwritten HDF5 file fails
    here), then checks the provenance attributes (:data:`CELL_ATTRIBUTES`, and
    :data:`BLOCK_ATTRIBUTES` for a block), the variables the maps need, and that the file
    holds the cell of its path and the realisations of its block (``realizations``; None:
    the nominal run, realisation 0).

    Returns
    -------
    str or None
        A short reason, e.g. ``unreadable (NetCDF: HDF error)``.
    """
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="netcdf4") as opened:
            dataset = opened.load()
    except FileNotFoundError:
        return "missing"
    except Exception as exc:  # netCDF4/HDF5 raise OSError, RuntimeError, ValueError, ...
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return f"unreadable ({text})"
    expected = CELL_ATTRIBUTES + (BLOCK_ATTRIBUTES if realizations is not None else ())
    missing = [name for name in expected if name not in dataset.attrs]
    if missing:
        return (f"provenance attribute {missing[0]} missing (not a finished drillsim cell "
                "file)")
    absent = [name for name in REQUIRED_VARIABLES if name not in dataset.data_vars]
    if absent:
        return f"variable {absent[0]} missing"
    for name, value, unit in (("V0", cell.V0, "m s-1"), ("Omega", cell.Omega, "rad s-1")):
        stored = float(dataset[name]) if name in dataset.coords else math.nan
        if not math.isclose(stored, value, rel_tol=1e-12):
            return f"holds {name} = {stored!r} {unit}, not the {value!r} {unit} of its cell {cell}"
    held = [int(i) for i in dataset["realization"].values] if "realization" in dataset.coords else []
    wanted = [0] if realizations is None else list(realizations)
    if held != wanted:
        return f"holds realisations {held}, expected {wanted}"
    if realizations is not None and (dataset.attrs["realization_range"]
                                     != f"{realizations.start}:{realizations.stop}"):
        return (f"realization_range {dataset.attrs['realization_range']!r}, expected "
                f"'{realizations.start}:{realizations.stop}'")
    return None


def check_cell_files(plan: StudyPlan, root: str = CELLS_DIR) -> list[tuple[str, str]]:
    """``(path, reason)`` of every cell file of ``plan`` that cannot be aggregated.

    Every nominal file of both grids and every block file of the rop grid, checked by
    :func:`check_cell_file`; an empty list when all are sound.
    """
    problems = []
    for cell in plan.nominal_cells:
        path = nominal_path(cell, root)
        reason = check_cell_file(path, cell)
        if reason:
            problems.append((path, reason))
    for cell in plan.stochastic_cells:
        for block in range(plan.n_blocks):
            path = block_path(cell, block, root)
            reason = check_cell_file(path, cell, plan.block_realizations(block))
            if reason:
                problems.append((path, reason))
    return problems


def cell_scalars(dataset) -> "xr.Dataset":
    """The per-realisation scalars of a cell file, with V0 and Omega as length-1 dims."""
    names = [name for name in SCALAR_VARIABLES if name in dataset.data_vars]
    scalars = dataset[names]
    scalars = scalars.drop_vars([c for c in scalars.coords
                                 if c not in ("V0", "Omega", "realization")])
    scalars.attrs = {}
    return scalars.expand_dims(["V0", "Omega"])


def _grid_coords_display(ds):
    """Add m/h and rpm convenience coordinates next to the SI V0 and Omega."""
    ds = ds.assign_coords(
        V0_m_per_h=("V0", np.round(ds["V0"].values / M_PER_H, CELL_DECIMALS),
                    {"units": "m h-1", "long_name": "imposed axial velocity V0 (display unit)"}),
        Omega_rpm=("Omega", np.round(ds["Omega"].values / RPM, CELL_DECIMALS),
                   {"units": "rpm", "long_name": "imposed rotation speed Omega (display unit)"}),
    )
    if "realization" in ds.coords:
        ds["realization"].attrs.update({"units": "1",
                                        "long_name": "realisation index of the bit-rock parameters"})
    if "failure_reason" in ds.data_vars:
        ds["failure_reason"].attrs.update({"units": "1",
                                           "long_name": "why a failed run failed (empty when ok)"})
    ds["V0"].attrs.update({"units": "m s-1", "long_name": "imposed axial velocity V0"})
    ds["Omega"].attrs.update({"units": "rad s-1", "long_name": "imposed rotation speed Omega"})
    return ds


def _combine(datasets):
    import xarray as xr

    return xr.combine_by_coords(datasets, combine_attrs="drop_conflicts",
                                data_vars="all", coords="different", compat="no_conflicts",
                                join="outer")


def _cell_mask(ds, cells: Sequence[Cell]):
    import xarray as xr

    mask = np.zeros((ds.sizes["V0"], ds.sizes["Omega"]), dtype=bool)
    v0, omega = ds["V0"].values, ds["Omega"].values
    for cell in cells:
        i = np.flatnonzero(np.isclose(v0, cell.V0, rtol=1e-12, atol=0))
        j = np.flatnonzero(np.isclose(omega, cell.Omega, rtol=1e-12, atol=0))
        if i.size and j.size:
            mask[i[0], j[0]] = True
    return xr.DataArray(mask, dims=("V0", "Omega"))


def deterministic_map(nominal_files: Mapping[Cell, str | os.PathLike],
                      efficiency_cells: Sequence[Cell], rop_cells: Sequence[Cell],
                      uts: float):
    """The nominal runs of both windows on one (V0, Omega) grid.

    Parameters
    ----------
    nominal_files : mapping Cell -> path
        Nominal cell files (every cell of both windows).
    efficiency_cells, rop_cells : sequence of Cell
        Cells of each window.
    uts : float
        Ultimate tensile strength, Pa, for the stress margin.

    Returns
    -------
    xarray.Dataset
        Dims (V0, Omega) over the union of the grids: ``rop`` (m s-1), ``efficiency`` (1),
        ``max_von_mises`` (Pa), ``stress_margin`` (Pa, NaN where failed), ``status``
        (0 ok, 1 failed, −1 not simulated: the cell belongs to neither grid), the other
        per-run scalars, and the masks ``in_efficiency_window`` and ``in_rop_window``.
    """
    import xarray as xr

    from .analysis import stress_margin

    def window(cells):
        return _combine([cell_scalars(_open(nominal_files[c])) for c in cells])

    parts = [window(efficiency_cells), window(rop_cells)]
    # Cells of neither grid come out NaN (status: float NaN) and are then flagged.
    merged = xr.merge(parts, join="outer", compat="no_conflicts", combine_attrs="override")
    merged = merged.isel(realization=0, drop=True)
    merged["status"] = merged["status"].fillna(STATUS_NOT_SIMULATED).astype(np.int8)
    if "failure_reason" in merged:
        merged["failure_reason"] = merged["failure_reason"].fillna("").astype(str).astype(object)
    merged["status"].attrs.update({"units": "1", "long_name": "run status (0 ok, 1 failed, "
                                   "-1 not simulated)",
                                   "flag_values": np.array([-1, 0, 1], dtype=np.int8),
                                   "flag_meanings": "not_simulated ok failed"})
    merged["stress_margin"] = stress_margin(merged.where(merged["status"] >= 0), uts)
    merged["stress_margin"].attrs.update({"units": "Pa"})
    for name, cells in (("in_efficiency_window", efficiency_cells), ("in_rop_window", rop_cells)):
        merged[name] = _cell_mask(merged, cells).astype(np.int8)
        merged[name].attrs = {"units": "1", "long_name": f"cell belongs to the {name[3:]} grid "
                              "(1) or not (0)"}
    merged = _grid_coords_display(merged)
    merged.attrs = {"title": "drillsim deterministic (nominal) maps", "uts_pa": float(uts),
                    **_provenance(_open_attrs(nominal_files.values()))}
    return merged


def _open_attrs(paths) -> dict:
    import xarray as xr

    for path in paths:
        with xr.open_dataset(path, engine="netcdf4") as opened:
            return dict(opened.attrs)
    return {}


def _provenance(attrs: Mapping[str, Any]) -> dict:
    keys = ("Conventions", "drillsim_version", "config_fingerprint", "simulation_settings",
            "source_fingerprint", "uncertainty")
    return {key: attrs[key] for key in keys if key in attrs}


def window_map(ds, cells: Sequence[Cell]):
    """The part of a union map on the grid of ``cells`` (a window's cells)."""
    mask = _cell_mask(ds, cells)
    rows = np.flatnonzero(mask.values.any(axis=1))
    columns = np.flatnonzero(mask.values.any(axis=0))
    return ds.isel(V0=rows, Omega=columns)


def stochastic_map(block_files: Iterable[str | os.PathLike]):
    """Per-realisation scalars of every block file on dims (V0, Omega, realization).

    Returns
    -------
    xarray.Dataset
        ``rop``, ``efficiency``, ``max_von_mises``, ``status``, ``alpha_br``, ... with
        the ``realization`` index as coordinate.
    """
    paths = list(block_files)
    parts = [cell_scalars(_open(path)) for path in paths]
    combined = _combine(parts).transpose("V0", "Omega", "realization")
    combined["status"] = combined["status"].fillna(1).astype(np.int8)
    combined = _grid_coords_display(combined)
    combined.attrs = {"title": "drillsim stochastic study: per-realisation observables",
                      **_provenance(_open_attrs(paths))}
    return combined


def statistics_map(stochastic, uts: float, confidence: float = 0.95):
    """Monte Carlo statistics per cell (:func:`drillsim.analysis.cell_statistics`)."""
    from .analysis import cell_statistics

    stats = cell_statistics(stochastic, uts, confidence=confidence)
    stats = _grid_coords_display(stats)
    stats.attrs.update({"title": "drillsim Monte Carlo statistics per grid cell",
                        **_provenance(stochastic.attrs)})
    return stats


# ------------------------------------------------------------------------ optima


def find_optima(deterministic, statistics, plan: StudyPlan, stochastic=None) -> dict[str, Any]:
    """The efficiency, deterministic rop and robust optima (paper §4) as plain dicts.

    Returns
    -------
    dict
        ``efficiency_optimum``, ``deterministic_rop_optimum`` (from
        :class:`~drillsim.analysis.DeterministicOptimum`), ``robust_rop_optimum`` (from
        :class:`~drillsim.analysis.RobustOptimum`): each either the optimum's fields with
        ``"feasible": true`` or ``{"feasible": false, "reason": ...}`` when no cell is
        feasible; and ``settings`` (UTS in Pa, P_risk, confidence, realisations).
    """
    from .analysis import deterministic_optimum, robust_optimum

    def attempt(function, *args, **kwargs):
        try:
            return {"feasible": True, **function(*args, **kwargs).to_dict()}
        except ValueError as exc:
            return {"feasible": False, "reason": str(exc)}

    efficiency = window_map(deterministic, plan.efficiency_window.cells)
    rop = window_map(deterministic, plan.rop_window.cells)
    return {
        "efficiency_optimum": attempt(deterministic_optimum, efficiency, plan.uts,
                                      objective="efficiency",
                                      enforce_stress_limit=plan.efficiency_stress_limit),
        "deterministic_rop_optimum": attempt(deterministic_optimum, rop, plan.uts,
                                             objective="rop", enforce_stress_limit=True),
        "robust_rop_optimum": attempt(robust_optimum, statistics, p_risk=plan.p_risk,
                                      samples=stochastic, confidence=plan.confidence),
        "settings": {"uts_pa": plan.uts, "p_risk": plan.p_risk, "confidence": plan.confidence,
                     "n_realizations": plan.n_realizations,
                     "efficiency_stress_limit": plan.efficiency_stress_limit},
    }


#: Columns of the optima table (optima.csv / optima.md).
OPTIMA_FIELDS: tuple[str, ...] = (
    "optimum", "V0_m_per_s", "Omega_rad_per_s", "V0_m_per_h", "Omega_rpm", "objective",
    "value_si", "si_unit", "value_display", "display_unit", "interval_display",
    "constraint", "verdict",
)


def optima_rows(optima: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per optimum for the optima table (:data:`OPTIMA_FIELDS`)."""
    rows = []
    for name in ("efficiency_optimum", "deterministic_rop_optimum"):
        entry = optima[name]
        if not entry["feasible"]:
            rows.append({"optimum": name, "verdict": f"no feasible cell: {entry['reason']}"})
            continue
        si_unit = "1" if entry["objective"] == "efficiency" else "m s-1"
        rows.append({
            "optimum": name, "V0_m_per_s": entry["V0"], "Omega_rad_per_s": entry["Omega"],
            "V0_m_per_h": entry["V0_m_per_h"], "Omega_rpm": entry["Omega_rpm"],
            "objective": entry["objective"], "value_si": entry["value"], "si_unit": si_unit,
            "value_display": entry["value_display"], "display_unit": entry["display_unit"],
            "interval_display": "",
            "constraint": f"UTS - max von Mises = {entry['stress_margin'] / 1e6:.1f} MPa"
                          + ("" if entry["stress_limit_enforced"] else " (limit not enforced)"),
            "verdict": f"{entry['n_feasible']} of {entry['n_cells']} cells feasible",
        })
    entry = optima["robust_rop_optimum"]
    if not entry["feasible"]:
        rows.append({"optimum": "robust_rop_optimum",
                     "verdict": f"no feasible cell: {entry['reason']}"})
    else:
        best = entry["optimum"]
        rows.append({
            "optimum": "robust_rop_optimum", "V0_m_per_s": best["V0"],
            "Omega_rad_per_s": best["Omega"], "V0_m_per_h": best["V0_m_per_h"],
            "Omega_rpm": best["Omega_rpm"], "objective": "mean_rop",
            "value_si": best["mean_rop"], "si_unit": "m s-1",
            "value_display": best["mean_rop_m_per_h"], "display_unit": "m h-1",
            "interval_display": f"[{best['mean_rop_low'] / M_PER_H:.3f}, "
                                f"{best['mean_rop_high'] / M_PER_H:.3f}]",
            "constraint": f"P(UTS - max von Mises >= 0) = {best['p_constraint']:.3f} "
                          f"[{best['p_constraint_low']:.3f}, {best['p_constraint_high']:.3f}]"
                          f" >= {1 - entry['p_risk']:g}",
            "verdict": f"{entry['verdict']}"
                       + ("" if entry.get("paired_decisive") is None else
                          "; paired with the runner-up: "
                          + ("decisive" if entry["paired_decisive"] else "not decisive"))
                       + f"; {entry['n_feasible']} of {entry['n_cells']} cells feasible",
        })
    return rows


def comparison_rows(optima: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Our optima against the paper's (:func:`drillsim.analysis.compare_with_paper`).

    When an optimum has no feasible cell its rows have ``ours`` = NaN.
    """
    from .analysis import (PAPER_RESULTS, DeterministicOptimum, RobustOptimum,
                           compare_with_paper)

    entries = {name: optima[name] for name in ("efficiency_optimum", "deterministic_rop_optimum",
                                                "robust_rop_optimum")}
    if all(entry["feasible"] for entry in entries.values()):
        def deterministic(entry):
            return DeterministicOptimum(**{k: v for k, v in entry.items() if k != "feasible"})

        robust_entry = dict(entries["robust_rop_optimum"])
        robust_entry.pop("feasible")
        from .analysis import CellEstimate

        robust = RobustOptimum(**{
            **robust_entry,
            "optimum": CellEstimate(**robust_entry["optimum"]),
            "runner_up": (CellEstimate(**robust_entry["runner_up"])
                          if robust_entry["runner_up"] else None),
            "feasible_cells": tuple(tuple(c) for c in robust_entry["feasible_cells"]),
        })
        return compare_with_paper(deterministic(entries["deterministic_rop_optimum"]), robust,
                                  deterministic(entries["efficiency_optimum"]))
    # Degenerate study (an optimum without a feasible cell): the paper's numbers alone.
    rows = []
    quantities = {"efficiency_optimum": ("efficiency", "%", 100.0),
                  "deterministic_rop_optimum": ("rop", "m h-1", 1.0 / M_PER_H),
                  "robust_rop_optimum": ("E[ROP]", "m h-1", 1.0 / M_PER_H)}
    for name, paper in PAPER_RESULTS.items():
        quantity, unit, factor = quantities[name]
        for q, u, value in (("V0", "m h-1", paper["V0"] / M_PER_H),
                            ("Omega", "rpm", paper["Omega"] / RPM),
                            (quantity, unit, paper["value"] * factor)):
            rows.append({"result": name, "quantity": q, "unit": u, "paper": value,
                         "ours": math.nan, "difference": math.nan})
    return rows


def write_table(rows: Sequence[Mapping[str, Any]], fields: Sequence[str],
                csv_path: str | os.PathLike, markdown_path: str | os.PathLike | None = None,
                title: str | None = None) -> None:
    """Write rows as CSV and, optionally, as a Markdown table (atomically)."""
    def cell_text(value):
        if isinstance(value, float):
            return "" if math.isnan(value) else f"{value:.6g}"
        return "" if value is None else str(value)

    from io import StringIO

    lines = []
    buffer = StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(fields), extrasaction="ignore",
                            lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({key: row.get(key, "") for key in fields})
    write_text_atomic(buffer.getvalue(), csv_path)
    if markdown_path is not None:
        if title:
            lines += [f"# {title}", ""]
        lines.append("| " + " | ".join(fields) + " |")
        lines.append("|" + "---|" * len(fields))
        for row in rows:
            lines.append("| " + " | ".join(cell_text(row.get(key, "")) for key in fields) + " |")
        write_text_atomic("\n".join(lines) + "\n", markdown_path)


def write_text_atomic(text: str, path: str | os.PathLike) -> Path:
    """Write text to ``path`` through a temporary file and a rename."""
    import uuid

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        temporary.write_text(text)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    return path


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


# ------------------------------------------------------------------------ convergence


def convergence_cells(plan: StudyPlan, optima: Mapping[str, Any]) -> list[tuple[Cell, str]]:
    """Cells whose convergence is reported, with their role.

    The robust optimum first (role ``robust_optimum``, when one exists), then the
    configured ``study.convergence_cells`` (role ``configured``), without repeats.
    """
    cells: list[tuple[Cell, str]] = []
    robust = optima.get("robust_rop_optimum", {})
    if robust.get("feasible"):
        best = robust["optimum"]
        cells.append((Cell(best["V0_m_per_h"], best["Omega_rpm"]), "robust_optimum"))
    for cell in plan.convergence_cells:
        if cell not in [c for c, _ in cells]:
            cells.append((cell, "configured"))
    return cells


def convergence_study(stochastic, cells: Sequence[tuple[Cell, str]], rel_tol: float = 0.01,
                      confidence: float = 0.95):
    """Monte Carlo convergence conv(N) of the ROP at the given cells.

    Parameters
    ----------
    stochastic : xarray.Dataset
        :func:`stochastic_map` output.
    cells : sequence of (Cell, str)
        Cells and their roles (:func:`convergence_cells`).
    rel_tol, confidence : float
        As in :func:`drillsim.statistics.convergence_verdict` and
        :func:`~drillsim.statistics.convergence_curve`.

    Returns
    -------
    dataset : xarray.Dataset
        Dims ``cell`` and ``n`` (number of successful realisations N = 1 … n): ``conv``,
        ``running_mean``, ``running_mean_low``, ``running_mean_high`` (m s-1, NaN past a
        cell's own n), with cell coordinates ``cell_V0`` (m s-1), ``cell_Omega``
        (rad s-1), ``cell_V0_m_per_h``, ``cell_Omega_rpm``, ``cell_label``, ``role``.
    verdicts : list of dict
        Per cell: labels, role, ``n_realizations``, ``n_excluded``, ``relative_change``,
        ``rel_tol``, ``converged``, final ``conv`` and E[ROP] in m/h.
    """
    import xarray as xr

    from .analysis import failed_realisations
    from .statistics import ConvergenceCurve, convergence_curve, convergence_verdict

    curves, verdicts = [], []
    for cell, role in cells:
        selected = stochastic.sel(V0=cell.V0, Omega=cell.Omega, method="nearest")
        # Failed as in the statistics: nonzero status or a NaN observable.
        rop = np.where(failed_realisations(selected).values, np.nan, selected["rop"].values)
        order = np.argsort(selected["realization"].values)
        if np.isfinite(rop).any():
            curve = convergence_curve(rop[order], confidence=confidence)
        else:  # every realisation failed: an empty curve, "not converged"
            empty = np.array([])
            curve = ConvergenceCurve(np.array([], dtype=int), empty, empty, empty, empty,
                                     confidence, int(rop.size))
        verdict = (convergence_verdict(curve, rel_tol) if curve.conv.size >= 2 else None)
        curves.append(curve)
        verdicts.append({
            "cell": str(cell), "V0_m_per_h": cell.V0_m_per_h, "Omega_rpm": cell.Omega_rpm,
            "role": role, "n_realizations": int(curve.conv.size),
            "n_excluded": curve.n_excluded,
            "relative_change": verdict.relative_change if verdict else math.nan,
            "rel_tol": float(rel_tol),
            "converged": bool(verdict.converged) if verdict else False,
            "conv_m_per_h": float(curve.conv[-1] / M_PER_H) if curve.conv.size else math.nan,
            "mean_rop_m_per_h": (float(curve.running_mean[-1] / M_PER_H) if curve.conv.size
                                 else math.nan),
        })
    n_max = max((c.conv.size for c in curves), default=0)

    def padded(name):
        out = np.full((len(curves), n_max), np.nan)
        for row, curve in enumerate(curves):
            values = getattr(curve, name)
            out[row, :values.size] = values
        return out

    long_names = {"conv": "convergence function sqrt((1/N) sum_n ROP_n^2)",
                  "running_mean": "running mean of ROP over the first N realisations",
                  "running_mean_low": f"lower {100 * confidence:g} % bound of the running mean",
                  "running_mean_high": f"upper {100 * confidence:g} % bound of the running mean"}
    dataset = xr.Dataset(
        {name: (("cell", "n"), padded(name), {"units": "m s-1", "long_name": long})
         for name, long in long_names.items()},
        coords={
            "n": ("n", np.arange(1, n_max + 1),
                  {"units": "1", "long_name": "number of successful realisations N"}),
            "cell_V0": ("cell", [c.V0 for c, _ in cells], {"units": "m s-1",
                                                           "long_name": "V0 of the cell"}),
            "cell_Omega": ("cell", [c.Omega for c, _ in cells],
                           {"units": "rad s-1", "long_name": "Omega of the cell"}),
            "cell_V0_m_per_h": ("cell", [c.V0_m_per_h for c, _ in cells],
                                {"units": "m h-1", "long_name": "V0 of the cell (display unit)"}),
            "cell_Omega_rpm": ("cell", [c.Omega_rpm for c, _ in cells],
                               {"units": "rpm", "long_name": "Omega of the cell (display unit)"}),
            "cell_label": ("cell", np.array([c.directory for c, _ in cells], dtype=object),
                           {"units": "1", "long_name": "cell directory below results/cells"}),
            "role": ("cell", np.array([r for _, r in cells], dtype=object),
                     {"units": "1", "long_name": "why the cell is reported (robust_optimum "
                                                 "or configured in study.convergence_cells)"}),
        },
        attrs={"title": "drillsim Monte Carlo convergence of the ROP",
               "rel_tol": float(rel_tol), "confidence": float(confidence),
               **_provenance(stochastic.attrs)},
    )
    return dataset, verdicts


#: Columns of the convergence verdict table (convergence/verdict.csv).
CONVERGENCE_FIELDS: tuple[str, ...] = (
    "cell", "V0_m_per_h", "Omega_rpm", "role", "n_realizations", "n_excluded",
    "relative_change", "rel_tol", "converged", "conv_m_per_h", "mean_rop_m_per_h",
)


def convergence_table(dataset) -> list[dict[str, Any]]:
    """Long table of a convergence dataset: one row per (cell, N), SI and m/h."""
    rows = []
    for k in range(dataset.sizes["cell"]):
        for index, n in enumerate(dataset["n"].values):
            conv = float(dataset["conv"].values[k, index])
            if math.isnan(conv):
                continue
            rows.append({
                "cell": str(dataset["cell_label"].values[k]), "role": str(dataset["role"].values[k]),
                "N": int(n), "conv_m_per_s": conv,
                "running_mean_m_per_s": float(dataset["running_mean"].values[k, index]),
                "running_mean_low_m_per_s": float(dataset["running_mean_low"].values[k, index]),
                "running_mean_high_m_per_s": float(dataset["running_mean_high"].values[k, index]),
            })
    return rows


#: Columns of :func:`convergence_table`.
CONVERGENCE_CURVE_FIELDS: tuple[str, ...] = (
    "cell", "role", "N", "conv_m_per_s", "running_mean_m_per_s", "running_mean_low_m_per_s",
    "running_mean_high_m_per_s",
)

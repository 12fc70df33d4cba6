"""Typed model and simulation parameters, loaded from the YAML configuration.

Every modelling choice that the paper (Cunha Jr, Soize & Sampaio 2015) leaves open is a
field here with a documented default; ``docs/model.md`` lists them. Units are SI
throughout: m, s, kg, N, Pa, rad.

One source, one path
--------------------
The JSON schema shipped in the package, ``drillsim/config.schema.yaml`` (:data:`SCHEMA_PATH`;
``workflow/schemas/config.schema.yaml`` links to it), is the single source of

* every **default** (the dataclass field defaults below are read from it, the pipeline's
  defaults are filled in from it, ``config/README.md`` is generated from it:
  ``python -m drillsim.config --markdown > config/README.md``);
* every **per-key rule**: the keys of each section (unknown keys are errors), types,
  allowed values and ranges.

:func:`validate_config` (the whole config, used by the pipeline) and :func:`config_section`
(one section, used by every reader of a section: :meth:`ModelParameters.from_dict`,
:meth:`SimulationSettings.from_dict`, :class:`drillsim.pipeline.grids.StudyPlan`, ...) apply
it the same way: numbers written as strings are read (:func:`coerce_numeric_strings`),
the schema is checked and missing keys take its defaults. What a schema cannot say lives
here once: finite numbers (:func:`_coerce`) and the cross-field rules of the model and the
simulation (``R_int < R_ext < R_bh``, ``time_step <= t_final``, ...); the cross-field rules
of the study (windows, convergence cells, the laws) live in :mod:`drillsim.pipeline` and
:mod:`drillsim.uq.laws`. Only ``model.n_elements >= 4`` is also tested before the schema,
so that its message gives the reason.

Any wrong value raises :class:`ConfigError` with a one-line message that names the key,
for example ``model.outer_radius: must be greater than model.inner_radius (0.05), got 0.04``.
:func:`load_config` is the one YAML config loader (files merged as Snakemake merges
``--configfile`` files).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
import numbers
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type or out of range."""


#: The configuration schema: keys, types, ranges, descriptions and defaults.
SCHEMA_PATH = Path(__file__).resolve().with_name("config.schema.yaml")


@functools.cache
def _schema_text() -> str:
    return SCHEMA_PATH.read_text()


def schema() -> dict[str, Any]:
    """The configuration schema (a fresh copy of :data:`SCHEMA_PATH`, parsed)."""
    return yaml.safe_load(_schema_text())


@functools.cache
def _cached_schema() -> dict[str, Any]:
    return schema()


def schema_defaults(node: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Nested dict of the schema's defaults (every key that has one; objects recursively).

    Parameters
    ----------
    node : mapping, optional
        A schema node with ``properties``; default: the whole schema.
    """
    node = _cached_schema() if node is None else node
    out: dict[str, Any] = {}
    for name, sub in node.get("properties", {}).items():
        if sub.get("type") == "object" and "properties" in sub:
            out[name] = schema_defaults(sub)
        elif "default" in sub:
            out[name] = copy.deepcopy(sub["default"])
    return out


def schema_default(key: str) -> Any:
    """Schema default of a dotted key (``"simulation.t_final"``); lists become tuples."""
    node = _cached_schema()
    for part in key.split("."):
        node = node["properties"][part]
    value = copy.deepcopy(node["default"])
    return tuple(value) if isinstance(value, list) else value


#: Static correction vectors the reduced basis can hold (see drillsim.fe.reduction).
STATIC_CORRECTION_NAMES: tuple[str, ...] = tuple(
    _cached_schema()["properties"]["model"]["properties"]["reduced_basis"]["properties"][
        "static_corrections"
    ]["items"]["enum"]
)


@dataclass(frozen=True)
class WallContact:
    """Wall shock (Hunt–Crossley, paper eq. 2) and Coulomb friction (eqs. 3–4).

    Attributes
    ----------
    stiffness_linear : float
        k_FS1, N/m.
    stiffness_cubic : float
        k_FS2, N/m³.
    damping : float
        c_FS, N s/m⁴ (force −c_FS |δ|³ δ̇).
    friction : float
        μ_FS, pipe/wall friction coefficient (the paper gives none; 0.3 is a typical
        steel/rock side-friction value).
    sign_velocity : float
        ε, m/s: the Coulomb sign is regularised as tanh(v/ε), with v = u̇ for the axial
        friction and v = R_bh θ̇x (the surface speed) for the friction torque.
    """

    stiffness_linear: float = schema_default("model.wall.stiffness_linear")
    stiffness_cubic: float = schema_default("model.wall.stiffness_cubic")
    damping: float = schema_default("model.wall.damping")
    friction: float = schema_default("model.wall.friction")
    sign_velocity: float = schema_default("model.wall.sign_velocity")


@dataclass(frozen=True)
class BitRock:
    """Nominal bit-rock interaction law (paper eqs. 5–6).

    Attributes
    ----------
    alpha : float
        α_BR, rate of change of the bit-rock force, s/m.
    gamma : float
        Γ_BR, bit-rock limit force, N.
    mu : float
        μ_BR, bit-rock friction coefficient.
    """

    alpha: float = schema_default("model.bit_rock.alpha")
    gamma: float = schema_default("model.bit_rock.gamma")
    mu: float = schema_default("model.bit_rock.mu")


@dataclass(frozen=True)
class ReducedBasisSettings:
    """How the reduced basis Φ is chosen (paper §2.5; model.md §5).

    Attributes
    ----------
    n_modes : int
        Number of normal modes kept (the paper's 49), used when ``cutoff_hz`` is None.
    cutoff_hz : float or None
        If set, keep every mode with natural frequency below this value, Hz.
    axial_torsional_cutoff_hz : float or None
        If set, also keep every axial and torsional mode below this value, Hz (the modes
        the bit force and torque drive), beyond ``n_modes`` or ``cutoff_hz``.
    static_corrections : tuple of str
        Static correction vectors appended to the modes and M-orthonormalised against
        them: any of ``"bit_force"`` (static response to a unit axial force at the bit),
        ``"bit_torque"`` (to a unit torque at the bit), ``"uniform_axial"`` and
        ``"uniform_torque"`` (to a unit axial load or torque per length along the string,
        the shape of the wall friction). Default: all four, because the reduced-basis
        convergence study (docs/model.md#verification-measured-teststest_dynamicspy)
        shows that modes alone converge slowly for the point loads at the bit and for the
        distributed wall friction (which sets the axial force and torque at the drive,
        where the stress peaks); ``[]`` gives the paper's pure 49-mode basis.
    """

    n_modes: int = schema_default("model.reduced_basis.n_modes")
    cutoff_hz: float | None = schema_default("model.reduced_basis.cutoff_hz")
    axial_torsional_cutoff_hz: float | None = schema_default(
        "model.reduced_basis.axial_torsional_cutoff_hz"
    )
    static_corrections: tuple[str, ...] = schema_default("model.reduced_basis.static_corrections")


@dataclass(frozen=True)
class ModelParameters:
    """Physical and discretisation parameters of the drillstring (model.md §2).

    Defaults are the paper's values (Table 1 and §2.4) and our documented choices.

    Attributes
    ----------
    length : float
        L, drillstring length, m.
    inner_radius, outer_radius : float
        R_int, R_ext, tube radii, m.
    borehole_radius : float
        R_bh, borehole radius, m (gap = R_bh − R_ext).
    density : float
        ρ, kg/m³.
    young_modulus : float
        E, Pa.
    poisson_ratio : float
        ν; G = E / (2 (1 + ν)).
    shear_factor : float
        κ_s, Timoshenko shear correction factor (6/7 in the paper).
    gravity : float
        g, m/s², acting along −z.
    damping : float
        c, 1/s: the mass-proportional part of [C] = c [M] + β [K].
    damping_stiffness : float
        β, s: the stiffness-proportional part of [C]; modal damping ratio
        ζ(ω) = c/(2ω) + βω/2:
        docs/model.md#damping-and-the-torsional-modes.
    n_elements : int
        Number of two-node beam elements (6 DOF per node).
    ultimate_tensile_strength : float
        UTS, Pa (paper eq. 24).
    initial_state : str
        ``"static"``: static equilibrium under gravity with wall contact;
        ``"straight"``: straight and centred.
    strain_measure : str
        ``"objective"`` (default): the shear strains γy = v' − θz, γz = w' + θy, invariant
        under a rigid spin; ``"literal"``: eq. 1 taken literally, γy = v' cos θx + w' sin θx
        − θz, γz = −v' sin θx + w' cos θx + θy with fixed-frame θy, θz (spinning a bent
        pipe changes its shear energy). model.md §3.
    wall, bit_rock, reduced_basis
        See :class:`WallContact`, :class:`BitRock`, :class:`ReducedBasisSettings`.
    """

    length: float = schema_default("model.length")
    inner_radius: float = schema_default("model.inner_radius")
    outer_radius: float = schema_default("model.outer_radius")
    borehole_radius: float = schema_default("model.borehole_radius")
    density: float = schema_default("model.density")
    young_modulus: float = schema_default("model.young_modulus")
    poisson_ratio: float = schema_default("model.poisson_ratio")
    shear_factor: float = schema_default("model.shear_factor")
    gravity: float = schema_default("model.gravity")
    damping: float = schema_default("model.damping")
    damping_stiffness: float = schema_default("model.damping_stiffness")
    n_elements: int = schema_default("model.n_elements")
    ultimate_tensile_strength: float = schema_default("model.ultimate_tensile_strength")
    initial_state: str = schema_default("model.initial_state")
    strain_measure: str = schema_default("model.strain_measure")
    wall: WallContact = field(default_factory=WallContact)
    bit_rock: BitRock = field(default_factory=BitRock)
    reduced_basis: ReducedBasisSettings = field(default_factory=ReducedBasisSettings)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None, prefix: str = "model") -> ModelParameters:
        """Build from the ``model:`` section of a config; missing keys take the defaults.

        The section is checked by the schema (:func:`config_section`), then by the
        cross-field rules (R_int < R_ext < R_bh). Raises :class:`ConfigError` naming the key.
        """
        _check_element_count(data, prefix)
        params = _build(cls, config_section({"model": data}, "model", prefix), prefix)
        _check_model(params, prefix)
        return params

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (YAML/JSON-serialisable), inverse of :meth:`from_dict`."""
        return _to_plain(self)

    # Derived section and material properties (model.md §1 check values).
    @property
    def shear_modulus(self) -> float:
        """G = E / (2(1 + ν)), Pa."""
        return self.young_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def area(self) -> float:
        """Cross-section area A = π (R_ext² − R_int²), m²."""
        return math.pi * (self.outer_radius**2 - self.inner_radius**2)

    @property
    def second_moment(self) -> float:
        """Area moment of inertia I = π (R_ext⁴ − R_int⁴) / 4, m⁴."""
        return math.pi * (self.outer_radius**4 - self.inner_radius**4) / 4.0

    @property
    def polar_moment(self) -> float:
        """Polar moment J = 2 I, m⁴."""
        return 2.0 * self.second_moment

    @property
    def sixth_moment(self) -> float:
        """I_r4 = ∫ (y² + z²)² dA = π (R_ext⁶ − R_int⁶) / 3, m⁶."""
        return math.pi * (self.outer_radius**6 - self.inner_radius**6) / 3.0

    @property
    def gap(self) -> float:
        """Radial clearance R_bh − R_ext, m."""
        return self.borehole_radius - self.outer_radius

    @property
    def element_length(self) -> float:
        """h = L / n_elements, m."""
        return self.length / self.n_elements

    @property
    def n_nodes(self) -> int:
        return self.n_elements + 1

    @property
    def n_dofs(self) -> int:
        return 6 * self.n_nodes


@dataclass(frozen=True)
class SimulationSettings:
    """Time integration and output settings.

    Their defaults and reasons:
    docs/model.md#choices-added-by-the-dynamics-all-in-simulation-or-model-of-the-config.

    Attributes
    ----------
    t_final : float
        End of the simulation and of the analysis window t_f, s (the simulation starts at
        t = 0). The default, 2 s, is the pipeline's default study's; the paper's 10 s is
        config/paper.yaml's.
    t_start : float
        Start of the analysis window, s (0 ≤ t_start < t_f): rop, efficiency, the largest
        stress and contact forces, impacts and the drilling indices are taken over
        [t_start, t_f], leaving the start-up transient out
        (docs/model.md#analysis-window-simulationt_start); the energy audit covers the whole
        simulation.
    time_step : float
        Newmark time step Δt, s: the step of ``step_control: fixed``, the first step of
        ``adaptive``; the output grid is ``output_stride`` × ``time_step`` in both.
    step_control : str
        ``"adaptive"``: the step follows the local error of the Newmark displacement
        (:mod:`drillsim.dynamics.integrator`); ``"fixed"``: Δt = ``time_step``, halved where a
        step fails (at most ``max_halvings`` times).
    max_time_step, min_time_step : float
        Bounds of the adaptive step, s; a step that must go below ``min_time_step`` fails
        the run.
    step_tolerance : float
        Adaptive control: local displacement error per step, relative to the state scale
        gap √(ρAL) (the reduced size of a gap-sized deflection).
    energy_tolerance : float
        A converged step is rejected when it creates more energy than this fraction of the
        energy that flowed in the step (drive work, dissipation, bit work, change).
    iteration : str
        ``"newton"`` (consistent tangent of the wall, friction and bit forces) or
        ``"fixed_point"`` (the paper's iteration, nonlinear forces lagged).
    tolerance : float
        Convergence of the iteration: correction ≤ tolerance × step increment (or below
        1e-12 × the state scale).
    max_iterations : int
        Iteration cap per step; beyond it the step is retried smaller.
    max_halvings : int
        ``step_control: fixed``: how many times a step may be halved before the run ends
        with a failure status.
    tangent_refresh : int
        Newton: at most this many steps between rebuilds of the tangent (it is rebuilt
        sooner when the contact set or the bit's contact with the rock changes).
    output_stride : int
        Time series every ``output_stride`` × ``time_step`` seconds.
    stations : tuple of float
        Positions x/L (0–1) where lateral displacement and contact force are recorded.
    stick_threshold : float
        The bit counts as stuck while it turns slower than this fraction of Ω (the
        fraction of time stuck, a drilling index;
        docs/model.md#observables-mechanicsobservablespy-dynamicsresultpy).
    stress_points : str
        Where the largest von Mises stress is sought: ``"recovered"`` (element centres and
        nodes, nodal strains recovered from the centres: second-order in the mesh at the
        clamped drive, where the stress peaks) or ``"centres"`` (element centres only, the
        first waves': first-order there):
        docs/model.md#observables-mechanicsobservablespy-dynamicsresultpy.
    initial_velocity : str
        ``"rigid"``: the string starts moving rigidly with the drive (u̇ = V0, θ̇x = Ω);
        ``"rest"``: it starts at rest and the drive speeds up over ``drive_ramp_time``.
    drive_ramp_time : float
        τ, s: with ``initial_velocity: rest`` the drive velocity follows
        V0 (1 − cos(π t/τ))/2 (and Ω likewise) up to t = τ; must be 0 with ``rigid``.
    """

    t_final: float = schema_default("simulation.t_final")
    t_start: float = schema_default("simulation.t_start")
    time_step: float = schema_default("simulation.time_step")
    step_control: str = schema_default("simulation.step_control")
    max_time_step: float = schema_default("simulation.max_time_step")
    min_time_step: float = schema_default("simulation.min_time_step")
    step_tolerance: float = schema_default("simulation.step_tolerance")
    energy_tolerance: float = schema_default("simulation.energy_tolerance")
    iteration: str = schema_default("simulation.iteration")
    tolerance: float = schema_default("simulation.tolerance")
    max_iterations: int = schema_default("simulation.max_iterations")
    max_halvings: int = schema_default("simulation.max_halvings")
    tangent_refresh: int = schema_default("simulation.tangent_refresh")
    output_stride: int = schema_default("simulation.output_stride")
    stations: tuple[float, ...] = schema_default("simulation.stations")
    stress_points: str = schema_default("simulation.stress_points")
    stick_threshold: float = schema_default("simulation.stick_threshold")
    initial_velocity: str = schema_default("simulation.initial_velocity")
    drive_ramp_time: float = schema_default("simulation.drive_ramp_time")

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any] | None, prefix: str = "simulation"
    ) -> SimulationSettings:
        """Build from the ``simulation:`` section of a config; missing keys take the defaults.

        The section is checked by the schema (:func:`config_section`), then by the
        cross-field rules below. Raises :class:`ConfigError` naming the key.
        """
        settings = _build(cls, config_section({"simulation": data}, "simulation", prefix), prefix)
        if settings.min_time_step > settings.max_time_step:
            raise ConfigError(
                f"{prefix}.min_time_step: must not exceed {prefix}.max_time_step "
                f"({settings.max_time_step}), got {settings.min_time_step}"
            )
        if settings.initial_velocity == "rest" and settings.drive_ramp_time <= 0:
            raise ConfigError(
                f"{prefix}.drive_ramp_time: must be > 0 with initial_velocity: rest "
                f"(a drive jumping from rest to V0, Omega is an impulse), "
                f"got {settings.drive_ramp_time}"
            )
        if settings.initial_velocity == "rigid" and settings.drive_ramp_time != 0:
            raise ConfigError(
                f"{prefix}.drive_ramp_time: must be 0 with initial_velocity: rigid "
                f"(the string already moves with the drive), got {settings.drive_ramp_time}"
            )
        if settings.t_start >= settings.t_final:
            raise ConfigError(
                f"{prefix}.t_start: must be below {prefix}.t_final ({settings.t_final}), "
                f"got {settings.t_start}"
            )
        if settings.time_step > settings.t_final:
            raise ConfigError(
                f"{prefix}.time_step: must not exceed {prefix}.t_final "
                f"({settings.t_final}), got {settings.time_step}"
            )
        return settings

    def to_dict(self) -> dict[str, Any]:
        return _to_plain(self)


def load_config(*paths: str | Path) -> dict[str, Any]:
    """Read YAML config files into one dict; errors name the file.

    Each file after the first is merged into the result as Snakemake merges
    ``--configfile`` files over the Snakefile's ``configfile:`` (a mapping is merged key by
    key, recursively; any other value replaces). Nothing is validated here: readers of a
    section validate it (:func:`config_section`), the pipeline the whole config
    (:func:`validate_config`).
    """
    if not paths:
        raise TypeError("load_config: expected at least one path")
    merged: dict[str, Any] = {}
    for path in paths:
        _merge_into(merged, _load_one(Path(path)))
    return merged


def _load_one(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping of sections")
    return data


def _merge_into(target: dict, source: Mapping) -> None:
    # snakemake.utils.update_config: mappings merge recursively, other values replace.
    for key, value in source.items():
        if isinstance(value, Mapping) and isinstance(target.get(key), dict):
            _merge_into(target[key], value)
        else:
            target[key] = copy.deepcopy(value)


def load_model_parameters(path: str | Path) -> ModelParameters:
    """Model parameters from the ``model:`` section of a YAML config file."""
    return ModelParameters.from_dict(load_config(path).get("model"))


# ----------------------------------------------------------------------------------------
# The schema: validation with defaults, numbers written as strings, one-line errors.


def validate_config(config: dict[str, Any]) -> dict[str, Any]:
    """Check a whole config against the schema and fill in its defaults, in place.

    Numbers written as strings are read first (:func:`coerce_numeric_strings`), then every
    key is checked and every missing key with a default is set (as
    ``snakemake.utils.validate(config, schema, set_default=True)`` does). The cross-field
    rules are :func:`drillsim.pipeline.checks.check_config`'s.

    Returns
    -------
    dict
        ``config`` itself.

    Raises
    ------
    ConfigError
        One line naming the key (:func:`describe_validation_error`) of the first error.
    """
    root = _cached_schema()
    coerce_numeric_strings(config, root)
    _raise_first_error(_validator(None), config, "")
    return config


def config_section(config: Mapping[str, Any], name: str, prefix: str | None = None) -> dict:
    """Section ``name`` of ``config``, checked by the schema, with every default filled in.

    A missing or null section is an empty one (every key takes its default). ``config`` is
    not modified: the result is a new dict.

    Parameters
    ----------
    config : mapping
        A (partial) config.
    name : str
        Section name, a key of the schema (``"model"``, ``"study"``, ...).
    prefix : str, optional
        How error messages name the section (default ``name``).

    Raises
    ------
    ConfigError
        One line naming the key.
    """
    prefix = name if prefix is None else prefix
    section = config.get(name)
    section = {} if section is None else copy.deepcopy(section)
    if not isinstance(section, Mapping):
        raise ConfigError(f"{prefix}: must be a mapping, got {type(section).__name__}")
    section = dict(section)
    coerce_numeric_strings(section, _section_schema(name))
    _raise_first_error(_validator(name), section, prefix)
    return section


@functools.cache
def _section_schema(name: str) -> dict[str, Any]:
    root = _cached_schema()
    return {**root["properties"][name], "$defs": root["$defs"]}


@functools.cache
def _validator(name: str | None):
    """A validator filling in the schema's defaults (None: the whole config)."""
    import jsonschema

    base = jsonschema.Draft202012Validator
    properties = base.VALIDATORS["properties"]

    def set_defaults(validator, subschemas, instance, node):
        # As snakemake.utils.validate(set_default=True), with a copy of each default.
        if isinstance(instance, dict):
            for key, subschema in subschemas.items():
                if "default" in subschema and key not in instance:
                    instance[key] = copy.deepcopy(subschema["default"])
        yield from properties(validator, subschemas, instance, node)

    # numpy scalars are numbers (YAML gives none; library callers may).
    checker = base.TYPE_CHECKER.redefine_many(
        {
            "number": lambda _, v: isinstance(v, numbers.Real) and not isinstance(v, bool),
            "integer": lambda _, v: (
                (isinstance(v, numbers.Integral) and not isinstance(v, bool))
                or (isinstance(v, float) and v.is_integer())
            ),
        }
    )
    cls = jsonschema.validators.extend(base, {"properties": set_defaults}, type_checker=checker)
    return cls(_cached_schema() if name is None else _section_schema(name))


def _raise_first_error(validator, instance, prefix: str) -> None:
    for error in validator.iter_errors(instance):
        raise ConfigError(describe_validation_error(error, prefix)) from None


def describe_validation_error(error, prefix: str = "") -> str:
    """One line naming the config key of a :class:`jsonschema.ValidationError`.

    ``study.p_risk: 1.5 is greater than the maximum of 1``; for an unknown key
    ``study.colour: unknown key (expected one of: ...)``; for a list item
    ``model.reduced_basis.static_corrections: item 0: 'x' is not one of [...]``.

    Parameters
    ----------
    error : jsonschema.ValidationError
    prefix : str
        Dotted key of the validated instance (``""`` for a whole config).
    """
    names = [prefix] if prefix else []
    items = []
    for part in error.absolute_path:
        (items if isinstance(part, int) else names).append(str(part))
    path = ".".join(names)
    if error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
        allowed = set((error.schema or {}).get("properties", {}))
        unknown = sorted(set(error.instance) - allowed)
        if unknown:
            key = f"{path}.{unknown[0]}" if path else str(unknown[0])
            expected = ", ".join(sorted(allowed))
            return f"{key}: unknown key (expected one of: {expected})"
    where = "".join(f"item {index}: " for index in items)
    return f"{path or 'config'}: {where}{error.message}"


def coerce_numeric_strings(config: dict, schema: Mapping[str, Any]) -> list[str]:
    """Read numbers written as strings where the schema expects a number, in place.

    YAML 1.1 (PyYAML) reads ``2e-4`` or ``1e10`` (no dot, or no sign in the exponent) as
    strings. The rule: where the schema expects a ``number``, a string that Python's
    ``float()`` reads as a finite number becomes that number; any other string is left for
    the schema to refuse. Integers are never read from strings.

    Parameters
    ----------
    config : dict
        A config or a section (modified in place).
    schema : mapping
        Its schema node (:func:`schema` for a whole config); ``$ref`` to ``#/$defs/...``
        are followed in ``schema``.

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
                    value[name] = visit(
                        value[name], properties[name], f"{key}.{name}" if key else name
                    )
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


# ----------------------------------------------------------------------------------------
# Typed building from a checked section.


def _build(cls, data: Mapping[str, Any], prefix: str):
    """``cls`` from a section the schema has checked and completed (nested dataclasses too)."""
    hints = typing.get_type_hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        values[f.name] = _coerce(data[f.name], hints[f.name], f"{prefix}.{f.name}")
    return cls(**values)


def _coerce(value: Any, hint: Any, key: str):
    """The checked ``value`` as the field type ``hint``; numbers must be finite."""
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return _build(hint, value, key)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        return None if value is None else _coerce(value, args[0], key)
    if origin is tuple:
        (item,) = {a for a in typing.get_args(hint) if a is not Ellipsis}
        return tuple(_coerce(v, item, key) for v in value)
    if hint is float:
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{key}: must be a finite number, got {value}")
        return value
    if hint is int:
        return int(value)
    if hint in (str, bool):
        return value
    raise TypeError(f"unsupported config type {hint} for {key}")


def _to_plain(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: _to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [_to_plain(v) for v in obj]
    return obj


def _check_element_count(data: Any, prefix: str) -> None:
    # Also the schema's minimum; tested first so that the message gives the reason.
    n = data.get("n_elements") if isinstance(data, Mapping) else None
    if isinstance(n, numbers.Integral) and not isinstance(n, bool) and n < 4:
        raise ConfigError(
            f"{prefix}.n_elements: must be >= 4 (each field group needs free "
            f"DOFs for its modes), got {n}"
        )


def _check_model(p: ModelParameters, prefix: str) -> None:
    """Cross-field rules of the model section (the schema checks each key alone)."""
    if p.inner_radius >= p.outer_radius:
        raise ConfigError(
            f"{prefix}.outer_radius: must be greater than {prefix}.inner_radius "
            f"({p.inner_radius}), got {p.outer_radius}"
        )
    if p.borehole_radius <= p.outer_radius:
        raise ConfigError(
            f"{prefix}.borehole_radius: must be greater than {prefix}.outer_radius "
            f"({p.outer_radius}): the borehole is smaller than the pipe, got {p.borehole_radius}"
        )


# ----------------------------------------------------------------------------------------
# config/README.md: every key of the schema.

_MARKDOWN_HEADER = """\
# Configuration keys

<!-- Generated from src/drillsim/config.schema.yaml; do not edit. Regenerate with
     python -m drillsim.config --markdown > config/README.md
     (tests/test_defaults.py fails when this file is stale). -->

Every key of the drillsim configuration: `config/config.yaml` holds the defaults, the
other files of this directory are partial configs merged over it
(`snakemake --configfile config/paper.yaml`). A missing key takes its default; an unknown
key is an error. SI units unless the description says otherwise (operating windows in
m/h and rpm). The schema, `src/drillsim/config.schema.yaml`, is the one source of the
defaults and of the rules of each key; `drillsim.config` documents what is checked beyond
it.
"""


def _markdown_type(node: Mapping[str, Any], root: Mapping[str, Any]) -> str:
    while "$ref" in node:
        name = node["$ref"].rpartition("/")[2]
        if root["$defs"][name].get("type") == "object":
            return f"{name} (below)"
        target = root
        for part in node["$ref"][2:].split("/"):
            target = target[part]
        node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    if "enum" in node:
        return " \\| ".join(f"`{v}`" for v in node["enum"])
    if "oneOf" in node:
        return " or ".join(_markdown_type(branch, root) for branch in node["oneOf"])
    kinds = node.get("type", "")
    kinds = [kinds] if isinstance(kinds, str) else list(kinds)
    text = " or ".join(kinds)
    if "array" in kinds and "items" in node:
        text = f"list of {_markdown_type(node['items'], root)}"
    bounds = []
    for key, symbol in (
        ("minimum", "≥"),
        ("exclusiveMinimum", ">"),
        ("maximum", "≤"),
        ("exclusiveMaximum", "<"),
    ):
        if key in node:
            bounds.append(f"{symbol} {node[key]:g}")
    return text + (f" ({', '.join(bounds)})" if bounds else "")


def _markdown_value(value: Any) -> str:
    if value is None:
        return "`null`"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, float):
        return f"`{value:.12g}`"
    if isinstance(value, (dict, list)):
        return "`" + yaml.safe_dump(value, default_flow_style=True, width=1000).strip() + "`"
    return f"`{value}`"


def markdown_reference() -> str:
    """``config/README.md``: one table per section (key, type, default, description).

    Generated from the schema (:data:`SCHEMA_PATH`) so that it cannot go stale; the units
    are in the descriptions.
    """
    root = _cached_schema()
    lines = [_MARKDOWN_HEADER]

    def rows(node: Mapping[str, Any], prefix: str) -> list[str]:
        out = []
        for name, sub in node.get("properties", {}).items():
            key = f"{prefix}.{name}"
            if sub.get("type") == "object" and "properties" in sub:
                out += rows(sub, key)
                continue
            description = " ".join(str(sub.get("description", "")).split()).replace("|", "\\|")
            default = _markdown_value(sub["default"]) if "default" in sub else "(required)"
            out.append(f"| `{key}` | {_markdown_type(sub, root)} | {default} | {description} |")
        return out

    for section, node in root["properties"].items():
        description = " ".join(str(node.get("description", "")).split())
        lines += [
            f"## `{section}`",
            "",
            description,
            "",
            "| key | type | default | meaning, unit |",
            "| --- | --- | --- | --- |",
            *rows(node, section),
            "",
        ]
    for name, node in root["$defs"].items():
        if node.get("type") != "object":
            continue
        lines += [
            f"## `{name}`: the value of a key of type {name}",
            "",
            "| key | type | default | meaning, unit |",
            "| --- | --- | --- | --- |",
            *rows(node, name),
            "",
        ]
    return "\n".join(lines).rstrip() + "\n"


def _main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m drillsim.config", description="The configuration schema."
    )
    parser.add_argument(
        "--markdown", action="store_true", help="print config/README.md (every key)"
    )
    args = parser.parse_args(argv)
    if args.markdown:
        print(markdown_reference(), end="")
    else:
        parser.print_help()
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())

"""Typed model and simulation parameters, loaded from the YAML configuration.

Every modelling choice that the paper (Cunha Jr, Soize & Sampaio 2015) leaves open is a
field here with a documented default; ``docs/model.md`` lists them. Units are SI
throughout: m, s, kg, N, Pa, rad.

The configuration file has (among the pipeline's own sections) a ``model:`` section read
by :func:`ModelParameters.from_dict` and a ``simulation:`` section read by
:func:`SimulationSettings.from_dict`. Any wrong value raises :class:`ConfigError` with a
one-line message that names the key, for example
``model.outer_radius: must be greater than model.inner_radius (0.05), got 0.04``.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

#: Static correction vectors the reduced basis can hold (see drillsim.fe.reduction).
STATIC_CORRECTION_NAMES = ("bit_force", "bit_torque", "uniform_axial", "uniform_torque")


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type or out of range."""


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

    stiffness_linear: float = 1.0e10
    stiffness_cubic: float = 1.0e16
    damping: float = 1.0e16
    friction: float = 0.3
    sign_velocity: float = 1.0e-3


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

    alpha: float = 400.0
    gamma: float = 30.0e3
    mu: float = 0.4


@dataclass(frozen=True)
class ReducedBasisSettings:
    """How the reduced basis Φ is chosen (paper §2.5; model.md §8).

    Attributes
    ----------
    n_modes : int
        Number of normal modes kept (the paper's 49), used when ``cutoff_hz`` is None.
    cutoff_hz : float or None
        If set, keep every mode with natural frequency below this value, Hz.
    static_corrections : tuple of str
        Static correction vectors appended to the modes and M-orthonormalised against
        them: any of ``"bit_force"`` (static response to a unit axial force at the bit),
        ``"bit_torque"`` (to a unit torque at the bit), ``"uniform_axial"`` and
        ``"uniform_torque"`` (to a unit axial load or torque per length along the string,
        the shape of the wall friction). Default: all four, because the reduced-basis
        convergence study (docs/model.md) shows that modes alone converge slowly for the
        point loads at the bit and for the distributed wall friction (which sets the axial
        force and torque at the drive, where the stress peaks); ``[]`` gives the paper's
        pure 49-mode basis.
    """

    n_modes: int = 49
    cutoff_hz: float | None = None
    static_corrections: tuple[str, ...] = (
        "bit_force",
        "bit_torque",
        "uniform_axial",
        "uniform_torque",
    )


@dataclass(frozen=True)
class ModelParameters:
    """Physical and discretisation parameters of the drillstring (model.md §1–8).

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
        c, 1/s: [C] = c [M].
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

    length: float = 100.0
    inner_radius: float = 0.050
    outer_radius: float = 0.080
    borehole_radius: float = 0.095
    density: float = 7900.0
    young_modulus: float = 203.0e9
    poisson_ratio: float = 0.3
    shear_factor: float = 6.0 / 7.0
    gravity: float = 9.81
    damping: float = 0.01
    n_elements: int = 500
    ultimate_tensile_strength: float = 650.0e6
    initial_state: str = "static"
    strain_measure: str = "objective"
    wall: WallContact = field(default_factory=WallContact)
    bit_rock: BitRock = field(default_factory=BitRock)
    reduced_basis: ReducedBasisSettings = field(default_factory=ReducedBasisSettings)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None, prefix: str = "model") -> ModelParameters:
        """Build from the ``model:`` section of a config; missing keys take defaults."""
        params = _build(cls, data or {}, prefix)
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
    """Time integration and output settings (model.md §8).

    Attributes
    ----------
    t_final : float
        End of the analysis window t_f, s (the window starts at t_0 = 0).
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
    initial_velocity : str
        ``"rigid"``: the string starts moving rigidly with the drive (u̇ = V0, θ̇x = Ω);
        ``"rest"``: it starts at rest and the drive speeds up over ``drive_ramp_time``.
    drive_ramp_time : float
        τ, s: with ``initial_velocity: rest`` the drive velocity follows
        V0 (1 − cos(π t/τ))/2 (and Ω likewise) up to t = τ; must be 0 with ``rigid``.
    """

    t_final: float = 10.0
    time_step: float = 2.0e-4
    step_control: str = "adaptive"
    max_time_step: float = 1.0e-3
    min_time_step: float = 1.0e-8
    step_tolerance: float = 1.0e-7
    energy_tolerance: float = 0.05
    iteration: str = "newton"
    tolerance: float = 1.0e-6
    max_iterations: int = 30
    max_halvings: int = 4
    tangent_refresh: int = 200
    output_stride: int = 25
    stations: tuple[float, ...] = (0.25, 0.5, 0.75)
    initial_velocity: str = "rigid"
    drive_ramp_time: float = 0.0

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any] | None, prefix: str = "simulation"
    ) -> SimulationSettings:
        settings = _build(cls, data or {}, prefix)
        _positive(settings, prefix, "t_final", "time_step", "tolerance")
        _positive(settings, prefix, "max_iterations", "output_stride")
        _positive(
            settings, prefix, "max_time_step", "min_time_step", "step_tolerance", "energy_tolerance"
        )
        for key, allowed in (
            ("step_control", ("adaptive", "fixed")),
            ("iteration", ("newton", "fixed_point")),
            ("initial_velocity", ("rigid", "rest")),
        ):
            if getattr(settings, key) not in allowed:
                raise ConfigError(
                    f"{prefix}.{key}: must be one of {', '.join(allowed)}, "
                    f"got {getattr(settings, key)!r}"
                )
        if settings.min_time_step > settings.max_time_step:
            raise ConfigError(
                f"{prefix}.min_time_step: must not exceed {prefix}.max_time_step "
                f"({settings.max_time_step}), got {settings.min_time_step}"
            )
        if settings.drive_ramp_time < 0:
            raise ConfigError(
                f"{prefix}.drive_ramp_time: must be >= 0, got {settings.drive_ramp_time}"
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
        if settings.time_step > settings.t_final:
            raise ConfigError(
                f"{prefix}.time_step: must not exceed {prefix}.t_final "
                f"({settings.t_final}), got {settings.time_step}"
            )
        if settings.max_halvings < 0 or settings.tangent_refresh < 0:
            key = "max_halvings" if settings.max_halvings < 0 else "tangent_refresh"
            raise ConfigError(f"{prefix}.{key}: must be >= 0, got {getattr(settings, key)}")
        for s in settings.stations:
            if not 0.0 <= s <= 1.0:
                raise ConfigError(
                    f"{prefix}.stations: positions are fractions of L in [0, 1], got {s}"
                )
        return settings

    def to_dict(self) -> dict[str, Any]:
        return _to_plain(self)


def load_config(path: str | Path) -> dict[str, Any]:
    """Read a YAML config file into a dict; errors name the file."""
    path = Path(path)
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


def load_model_parameters(path: str | Path) -> ModelParameters:
    """Model parameters from the ``model:`` section of a YAML config file."""
    return ModelParameters.from_dict(load_config(path).get("model"))


# ----------------------------------------------------------------------------------------
# Generic typed loading from nested dicts.


def _build(cls, data: Mapping[str, Any], prefix: str):
    if not isinstance(data, Mapping):
        raise ConfigError(f"{prefix}: must be a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ConfigError(
            f"{prefix}.{unknown[0]}: unknown key (expected one of: {', '.join(sorted(names))})"
        )
    values = {}
    for name in names & set(data):
        values[name] = _coerce(data[name], hints[name], f"{prefix}.{name}")
    return cls(**values)


def _coerce(value: Any, hint: Any, key: str):
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return _build(hint, value if value is not None else {}, key)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if value is None:
            return None
        return _coerce(value, args[0], key)
    if origin is tuple:
        (item,) = {a for a in typing.get_args(hint) if a is not Ellipsis}
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{key}: must be a list, got {type(value).__name__}")
        return tuple(_coerce(v, item, key) for v in value)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            value = _number_from_string(value, key)
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{key}: must be a finite number, got {value}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            if isinstance(value, numbers.Real) and float(value).is_integer():
                return int(value)
            raise ConfigError(f"{key}: must be an integer, got {value!r}")
        return int(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: must be a string, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: must be true or false, got {value!r}")
        return value
    raise TypeError(f"unsupported config type {hint} for {key}")


def _number_from_string(value: Any, key: str) -> float:
    # YAML 1.1 reads "1e10" (no dot) as a string: accept numeric strings, reject the rest.
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    raise ConfigError(f"{key}: must be a number, got {value!r}")


def _to_plain(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: _to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [_to_plain(v) for v in obj]
    return obj


def _positive(obj, prefix: str, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not value > 0:
            raise ConfigError(f"{prefix}.{name}: must be > 0, got {value}")


def _check_model(p: ModelParameters, prefix: str) -> None:
    _positive(
        p,
        prefix,
        "length",
        "inner_radius",
        "outer_radius",
        "borehole_radius",
        "density",
        "young_modulus",
        "shear_factor",
        "n_elements",
        "ultimate_tensile_strength",
    )
    if p.n_elements < 4:
        raise ConfigError(
            f"{prefix}.n_elements: must be >= 4 (each field group needs free "
            f"DOFs for its modes), got {p.n_elements}"
        )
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
    if not -1.0 < p.poisson_ratio < 0.5:
        raise ConfigError(f"{prefix}.poisson_ratio: must be in (-1, 0.5), got {p.poisson_ratio}")
    for name in ("gravity", "damping"):
        if getattr(p, name) < 0:
            raise ConfigError(f"{prefix}.{name}: must be >= 0, got {getattr(p, name)}")
    if p.strain_measure not in ("objective", "literal"):
        raise ConfigError(
            f"{prefix}.strain_measure: must be 'objective' or 'literal', got {p.strain_measure!r}"
        )
    if p.initial_state not in ("static", "straight"):
        raise ConfigError(
            f"{prefix}.initial_state: must be 'static' or 'straight', got {p.initial_state!r}"
        )
    w = p.wall
    _positive(w, f"{prefix}.wall", "sign_velocity")
    for name in ("stiffness_linear", "stiffness_cubic", "damping", "friction"):
        if getattr(w, name) < 0:
            raise ConfigError(f"{prefix}.wall.{name}: must be >= 0, got {getattr(w, name)}")
    b = p.bit_rock
    _positive(b, f"{prefix}.bit_rock", "alpha", "gamma")
    if not 0 <= b.mu <= 1:
        raise ConfigError(f"{prefix}.bit_rock.mu: must be in [0, 1], got {b.mu}")
    rb = p.reduced_basis
    if rb.n_modes < 1:
        raise ConfigError(f"{prefix}.reduced_basis.n_modes: must be >= 1, got {rb.n_modes}")
    if rb.cutoff_hz is not None and rb.cutoff_hz <= 0:
        raise ConfigError(f"{prefix}.reduced_basis.cutoff_hz: must be > 0, got {rb.cutoff_hz}")
    for name in rb.static_corrections:
        if name not in STATIC_CORRECTION_NAMES:
            raise ConfigError(
                f"{prefix}.reduced_basis.static_corrections: unknown correction {name!r} "
                f"(expected one of: {', '.join(STATIC_CORRECTION_NAMES)})"
            )

"""Checks of a merged config beyond the schema, warnings and one-line error exits."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from drillsim.config import ConfigError, ModelParameters, SimulationSettings
from drillsim.pipeline.grids import Cell, StudyPlan


def check_config(config: Mapping[str, Any]) -> StudyPlan:
    """Check every section of a (schema-validated) config beyond what the schema can say.

    Builds :class:`~drillsim.config.ModelParameters`,
    :class:`~drillsim.config.SimulationSettings`,
    :class:`~drillsim.uq.laws.UncertaintyStudy` and the :class:`StudyPlan`, so that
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
    from drillsim.uq.laws import UncertaintyStudy

    ModelParameters.from_dict(config.get("model"))
    SimulationSettings.from_dict(config.get("simulation"))
    try:
        UncertaintyStudy.from_config(config.get("uncertainty") or {})
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    plan = StudyPlan.from_config(config)
    from drillsim.analysis.sensitivity import SensitivitySettings

    try:
        SensitivitySettings.from_config(config.get("sensitivity"))
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    choice = (config.get("plots") or {}).get("time_history_cell", "deterministic_optimum")
    if choice != "deterministic_optimum":
        if not (isinstance(choice, Sequence) and len(choice) == 2):
            raise ConfigError(
                f"plots.time_history_cell: must be deterministic_optimum or "
                f"[V0 m/h, Omega rpm], got {choice!r}"
            )
        cell = Cell(float(choice[0]), float(choice[1]))
        if cell not in plan.nominal_cells:
            raise ConfigError(
                f"plots.time_history_cell: {cell} is not a cell of "
                "study.efficiency_window or study.rop_window"
            )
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


def speed_warning(
    V0_m_per_h: float | None = None,
    Omega_rpm: float | None = None,
    names: tuple[str, str] = ("V0", "Omega"),
) -> list[str]:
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
    for value, key, unit, name in (
        (V0_m_per_h, "V0_m_per_h", "m/h", names[0]),
        (Omega_rpm, "Omega_rpm", "rpm", names[1]),
    ):
        if value is not None and value > PRACTICE_LIMITS[key]:
            warnings.append(
                f"{name} = {value:g} {unit} is far outside drilling practice "
                f"(<= {PRACTICE_LIMITS[key]:g} {unit}); the model runs but its rop, "
                "efficiency (it can exceed 1) and stress are not meaningful there"
            )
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
        warnings += speed_warning(
            v0, omega, (f"study.{key}.V0_m_per_h: upper edge", f"study.{key}.Omega_rpm: upper edge")
        )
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

    print(
        str(message).strip().splitlines()[0] if str(message).strip() else "invalid config",
        file=sys.stderr,
    )
    sys.stderr.flush()
    raise SystemExit(status)


def nominal_mismatch(config: Mapping[str, Any]) -> str | None:
    """A warning when the nominal bit-rock law is not the mean of the random one.

    The paper's deterministic study uses the means of the random parameters; the nominal
    runs here use ``model.bit_rock``. Returns None when they agree.
    """
    nominal = ModelParameters.from_dict(config.get("model")).bit_rock
    uncertainty = config.get("uncertainty") or {}
    differ = [
        name
        for name in ("alpha", "gamma", "mu")
        if name in uncertainty
        and not math.isclose(
            float(uncertainty[name]["mean"]), getattr(nominal, name), rel_tol=1e-12
        )
    ]
    if not differ:
        return None
    return (
        "model.bit_rock differs from the means in uncertainty for "
        + ", ".join(differ)
        + ": the nominal runs use model.bit_rock"
    )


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

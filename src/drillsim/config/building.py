"""Typed values from a checked section: the dataclasses built, numbers made finite.

The schema (:mod:`drillsim.config.validation`) has checked and completed the section;
what it cannot say is checked here once: every number must be finite
(:func:`finite_number`).
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any

from drillsim.config.validation import ConfigError


def finite_number(value: Any, key: str) -> float:
    """``value`` as a float; :class:`ConfigError` naming ``key`` unless it is finite.

    A JSON schema cannot refuse NaN or infinity (they compare false with every bound).
    """
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f"{key}: must be a finite number, got {value}")
    return value


def build_section(cls, data: Mapping[str, Any], prefix: str):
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
        return build_section(hint, value, key)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        return None if value is None else _coerce(value, args[0], key)
    if origin is tuple:
        (item,) = {a for a in typing.get_args(hint) if a is not Ellipsis}
        return tuple(_coerce(v, item, key) for v in value)
    if hint is float:
        return finite_number(value, key)
    if hint is int:
        return int(value)
    if hint in (str, bool):
        return value
    raise TypeError(f"unsupported config type {hint} for {key}")


def to_plain(obj):
    """Plain nested dict/list of a dataclass (YAML/JSON-serialisable)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [to_plain(v) for v in obj]
    return obj

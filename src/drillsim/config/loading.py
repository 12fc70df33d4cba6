"""Reading YAML config files: the one loader, files merged as Snakemake merges them."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from drillsim.config.model_parameters import ModelParameters
from drillsim.config.validation import ConfigError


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

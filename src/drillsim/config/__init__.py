"""Typed model and simulation parameters, loaded from the YAML configuration.

Every modelling choice that the paper (Cunha Jr, Soize & Sampaio 2015) leaves open is a
field here with a documented default; ``docs/model.md`` lists them. Units are SI
throughout: m, s, kg, N, Pa, rad.

One source, one path
--------------------
The JSON schema shipped in the package, ``drillsim/config.schema.yaml`` (:data:`SCHEMA_PATH`;
``workflow/schemas/config.schema.yaml`` links to it), is the single source of

* every **default** (the dataclass field defaults are read from it, the pipeline's
  defaults are filled in from it, ``config/README.md`` is generated from it:
  ``python -m drillsim.config --markdown > config/README.md``);
* every **per-key rule**: the keys of each section (unknown keys are errors), types,
  allowed values and ranges.

:func:`validate_config` (the whole config, used by the pipeline) and :func:`config_section`
(one section, used by every reader of a section: :meth:`ModelParameters.from_dict`,
:meth:`SimulationSettings.from_dict`, :class:`drillsim.pipeline.grids.StudyPlan`, ...) apply
it the same way: numbers written as strings are read (:func:`coerce_numeric_strings`),
the schema is checked and missing keys take its defaults. What a schema cannot say lives
here once: finite numbers (:func:`~drillsim.config.building.finite_number`) and the
cross-field rules of the model and the simulation (``R_int < R_ext < R_bh``,
``time_step <= t_final``, ...); the cross-field rules of the study (windows, convergence
cells, the laws) live in :mod:`drillsim.pipeline` and :mod:`drillsim.uq.laws`. Only
``model.n_elements >= 4`` is also tested before the schema, so that its message gives the
reason.

Any wrong value raises :class:`ConfigError` with a one-line message that names the key,
for example ``model.outer_radius: must be greater than model.inner_radius (0.05), got 0.04``.
:func:`load_config` is the one YAML config loader (files merged as Snakemake merges
``--configfile`` files).

Modules
-------
* :mod:`~drillsim.config.schema_file`: the schema file and its defaults;
* :mod:`~drillsim.config.validation`: the schema applied (:func:`validate_config`,
  :func:`config_section`), one-line errors, numbers written as strings, :class:`ConfigError`;
* :mod:`~drillsim.config.building`: typed values from a checked section, finite numbers;
* :mod:`~drillsim.config.model_parameters`: the ``model:`` section
  (:class:`ModelParameters`);
* :mod:`~drillsim.config.simulation_settings`: the ``simulation:`` section
  (:class:`SimulationSettings`);
* :mod:`~drillsim.config.loading`: the YAML loader (:func:`load_config`);
* :mod:`~drillsim.config.readme`: ``config/README.md``, generated from the schema.

Every public name is importable from ``drillsim.config``. The imports below are absolute:
the kernel cache key (:func:`drillsim._kernel_cache.kernel_sources`) follows them.
"""

from __future__ import annotations

from drillsim.config.building import finite_number
from drillsim.config.loading import load_config, load_model_parameters
from drillsim.config.model_parameters import (
    STATIC_CORRECTION_NAMES,
    BitRock,
    ModelParameters,
    ReducedBasisSettings,
    WallContact,
)
from drillsim.config.readme import markdown_reference
from drillsim.config.schema_file import SCHEMA_PATH, schema, schema_default, schema_defaults
from drillsim.config.simulation_settings import SimulationSettings
from drillsim.config.validation import (
    ConfigError,
    coerce_numeric_strings,
    config_section,
    describe_validation_error,
    validate_config,
)

__all__ = [
    "SCHEMA_PATH",
    "STATIC_CORRECTION_NAMES",
    "BitRock",
    "ConfigError",
    "ModelParameters",
    "ReducedBasisSettings",
    "SimulationSettings",
    "WallContact",
    "coerce_numeric_strings",
    "config_section",
    "describe_validation_error",
    "finite_number",
    "load_config",
    "load_model_parameters",
    "markdown_reference",
    "schema",
    "schema_default",
    "schema_defaults",
    "validate_config",
]

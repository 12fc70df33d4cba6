"""The accuracy rule: how large a numerical error of an observable the study accepts.

A discretisation error (step tolerance, basis, mesh, analysis window) of an observable of
value v is acceptable when

    |error| ≤ min(rel_tol·|v|, max(half_width_fraction·h, r/2)),

h the half-width of the study's 95 % Monte Carlo interval on its mean and r the study's
resolution of that observable (``study.rop_resolution_m_per_h``,
``study.efficiency_resolution``, ``study.stress_resolution_pa``): never more than 1 % of
the value, and no less than what the study can tell apart — half its resolution, or half
the Monte Carlo half-width where that is larger (docs/model.md#the-accuracy-rule-issue-28-item-3-drillsimconfigaccuracy).
The rule is read from the ``verification`` (``rel_tol``, ``half_width_fraction``) and
``study`` sections of a config.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from drillsim.config.building import finite_number
from drillsim.config.schema_file import schema_default
from drillsim.units import M_PER_H


@dataclass(frozen=True)
class AccuracyRule:
    """The accuracy rule's parameters (SI units).

    Attributes
    ----------
    rel_tol : float
        Relative part: an error never above rel_tol × |value|.
    half_width_fraction : float
        Monte Carlo part: errors up to this fraction of the 95 % half-width are accepted.
    rop_resolution : float
        The study's resolution of the rate of penetration, m/s.
    efficiency_resolution : float
        Of the drilling efficiency (a fraction).
    stress_resolution : float
        Of the largest von Mises stress, Pa.
    """

    rel_tol: float
    half_width_fraction: float
    rop_resolution: float
    efficiency_resolution: float
    stress_resolution: float

    @classmethod
    def from_config(cls, config: Mapping[str, Any] | None = None) -> AccuracyRule:
        """The rule of a config: ``verification.rel_tol``, ``half_width_fraction`` and the
        ``study`` resolutions, key by key (the schema's defaults for what is missing; no
        config: the defaults). Only these five keys are read."""
        config = config or {}

        def key(path: str) -> float:
            section, name = path.split(".")
            part = config.get(section) or {}
            return finite_number(part[name] if name in part else schema_default(path), path)

        return cls(
            rel_tol=key("verification.rel_tol"),
            half_width_fraction=key("verification.half_width_fraction"),
            rop_resolution=key("study.rop_resolution_m_per_h") * M_PER_H,
            efficiency_resolution=key("study.efficiency_resolution"),
            stress_resolution=key("study.stress_resolution_pa"),
        )

    def resolution(self, name: str) -> float:
        """The study's resolution of a ruled observable (SI), NaN for the others."""
        return {
            "rop": self.rop_resolution,
            "efficiency": self.efficiency_resolution,
            "max_von_mises": self.stress_resolution,
        }.get(name, math.nan)

    def bound(self, name: str, value: float, half_width: float = math.nan) -> float:
        """The largest acceptable error of observable ``name`` at ``value`` (SI).

        min(rel_tol·|value|, max(half_width_fraction·half_width, resolution/2)); a missing
        half-width (NaN: one realisation, or none) or resolution (an observable that is
        reported, not ruled) drops that term, and the relative part alone remains when
        both are missing.
        """
        floors = [
            f
            for f in (self.half_width_fraction * half_width, 0.5 * self.resolution(name))
            if math.isfinite(f)
        ]
        relative = self.rel_tol * abs(value)
        return float(min(relative, max(floors))) if floors else float(relative)

    @classmethod
    def stationarity_rule(cls, config: Mapping[str, Any] | None = None) -> dict[str, float]:
        """What the stationarity test of the analysis window depends on (a nominal job's
        ``accuracy`` entry): the rule's relative part, ``rel_tol``. A nominal run has no
        Monte Carlo part, and the resolutions are the decisions', not the simulation's:
        changing one reruns no simulation (at the default cells min(rel_tol·|v|, r/2) is
        the 1 % part anyway)."""
        return {"rel_tol": cls.from_config(config).rel_tol}

    def to_dict(self) -> dict[str, float]:
        return {
            "rel_tol": self.rel_tol,
            "half_width_fraction": self.half_width_fraction,
            "rop_resolution": self.rop_resolution,
            "efficiency_resolution": self.efficiency_resolution,
            "stress_resolution": self.stress_resolution,
        }

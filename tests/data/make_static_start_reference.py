"""Regenerate static_start_fixed_step.json: run with the release whose numbers it stores.

    python tests/data/make_static_start_reference.py > tests/data/static_start_fixed_step.json

Uses only the public API (build_model, simulate), so it runs on the previous release too.
"""

import json

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.model.build import build_model
from drillsim.dynamics.simulate import simulate
from drillsim.units import M_PER_H, RPM

model = build_model(ModelParameters())
cases = []
for v0, omega in ((20.0, 60.0), (35.0, 60.0)):
    r = simulate(model, v0 * M_PER_H, omega * RPM, SimulationSettings(t_final=2.0, output_stride=25),
                 progress=False)
    cases.append({"V0_m_per_h": v0, "Omega_rpm": omega, "t_final": 2.0, "rop": float(r.rop[0]),
                  "efficiency": float(r.efficiency[0]), "max_von_mises": float(r.max_von_mises[0]),
                  "relative_energy_residual": float(r.relative_energy_residual[0])})
print(json.dumps({"cases": cases}, indent=1))

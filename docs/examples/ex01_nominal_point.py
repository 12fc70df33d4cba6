"""Example 1: the paper's nominal operating point, from the library.

Builds the paper's model (500 elements, 49 modes + 4 static corrections), prints its lowest
natural frequencies, runs the nonlinear dynamics at V0 = 20 m/h (1/180 m/s) and
Ω = 60 rpm (2π rad/s) and prints the observables of the paper (eqs. 12, 23, 24) with the
energy audit. ``T_FINAL`` is short so that the example runs in seconds; the paper's window
is 10 s (``python docs/examples/ex01_nominal_point.py 10``).
"""

import sys

import numpy as np

from drillsim.config import ModelParameters, SimulationSettings
from drillsim.dynamics.simulate import simulate
from drillsim.model.build import build_model
from drillsim.units import M_PER_H, RPM

T_FINAL = 0.5  # s


def main(t_final: float = T_FINAL) -> dict:
    model = build_model(ModelParameters())
    basis = model.basis
    print("lowest natural frequencies (Hz):")
    for f, kind in list(zip(basis.frequencies_hz, basis.kinds))[:6]:
        print(f"  {f:8.4f}  {kind}")
    on_wall = model.static.contact_force < 0
    print(
        f"static state: {on_wall.sum()} of {on_wall.size} nodes on the wall, "
        f"from x = {model.fe.x[on_wall][0]:.1f} m to {model.fe.x[on_wall][-1]:.1f} m"
    )

    result = simulate(model, 20 * M_PER_H, 60 * RPM, SimulationSettings(t_final=t_final))
    summary = {
        "rop_m_per_h": float(result.rop_m_per_h[0]),
        "efficiency": float(result.efficiency[0]),
        "max_von_mises_mpa": float(result.max_von_mises[0] / 1e6),
        "max_von_mises_x_m": float(result.max_von_mises_x[0]),
        "energy_residual": float(result.relative_energy_residual[0]),
        "bit_speed_range_rad_s": (
            float(np.nanmin(result.series["bit_speed"][0])),
            float(np.nanmax(result.series["bit_speed"][0])),
        ),
    }
    print(
        f"over {t_final:g} s: rop {summary['rop_m_per_h']:.3f} m/h, "
        f"efficiency {summary['efficiency']:.4f}, "
        f"max von Mises {summary['max_von_mises_mpa']:.2f} MPa at x = "
        f"{summary['max_von_mises_x_m']:.1f} m, energy audit residual "
        f"{summary['energy_residual']:.1e}"
    )
    low, high = summary["bit_speed_range_rad_s"]
    print(f"bit speed between {low:.2f} and {high:.2f} rad/s (imposed {60 * RPM:.2f})")
    return summary


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else T_FINAL)

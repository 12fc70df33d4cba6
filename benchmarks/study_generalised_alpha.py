"""Generalised-α against Newmark's average acceleration on the modes that set the steps.

    python benchmarks/study_generalised_alpha.py

Issue 19, item 2 proposes a dissipative scheme (generalised-α, Chung & Hulbert 1993,
spectral radius ρ∞ < 1 at infinite frequency) to take fewer steps. The measurements of
BENCHMARKS.md put the local error that sets the step in the vectors below 100 Hz (the
bending modes carrying the wall contacts, the first torsional ones carrying the stick-slip):
there ωΔt ≤ 2π · 100 Hz × 0.26 ms ≈ 0.16 at the mean step of the verified defaults. This
script integrates one step of the oscillator ẍ + 2ζωẋ + ω²x = 0 from an exact state with
each scheme (the amplification matrix of (x, ẋ, ẍ)) and prints, per ωΔt, the local error
of the displacement (relative to the exact step's), the relative period error and the
numerical damping ratio of the principal roots, and the step count each scheme needs, at
equal local error, relative to the average-acceleration rule ((e_α/e_N)^(1/3), both
schemes' local errors being O(Δt³)).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def amplification(omega_dt, zeta, rho_inf):
    """Amplification matrix of (x, Δt ẋ, Δt² ẍ) for one step of generalised-α (ρ∞ = 1:
    Newmark's average acceleration, γ = ½, β = ¼)."""
    alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    alpha_f = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    w2, c = omega_dt**2, 2.0 * zeta * omega_dt
    # Unknowns at n+1: (x, v, a) in the scaled variables; rows: Newmark's two relations and
    # the balance (1−αm) a₁ + αm a₀ + c((1−αf) v₁ + αf v₀) + w²((1−αf) x₁ + αf x₀) = 0.
    lhs = np.array(
        [
            [1.0, 0.0, -beta],
            [0.0, 1.0, -gamma],
            [w2 * (1 - alpha_f), c * (1 - alpha_f), 1 - alpha_m],
        ]
    )
    rhs = np.array(
        [
            [1.0, 1.0, 0.5 - beta],
            [0.0, 1.0, 1.0 - gamma],
            [-w2 * alpha_f, -c * alpha_f, -alpha_m],
        ]
    )
    return np.linalg.solve(lhs, rhs)


def exact_step(omega_dt, zeta):
    """The exact step of (x, Δt ẋ) and Δt² ẍ of the state it starts from."""
    w2, c = omega_dt**2, 2.0 * zeta * omega_dt
    first_order = np.array([[0.0, 1.0], [-w2, -c]])
    return expm(first_order), first_order


def local_error(omega_dt, zeta, rho_inf):
    """|x_scheme − x_exact| after one step from (x, ẋ) = (1, 0), relative to 1, with ẍ
    consistent (the equation of motion) at the start."""
    step, first_order = exact_step(omega_dt, zeta)
    start = np.array([1.0, 0.0])
    accel = first_order[1] @ start
    scheme = amplification(omega_dt, zeta, rho_inf) @ np.array([1.0, 0.0, accel])
    return abs(scheme[0] - (step @ start)[0])


def period_and_damping(omega_dt, rho_inf):
    """Relative period error and damping ratio of the principal roots (ζ = 0)."""
    roots = np.linalg.eigvals(amplification(omega_dt, 0.0, rho_inf))
    principal = roots[np.argmin(np.abs(np.angle(roots) - omega_dt))]  # the root near e^{iωΔt}
    phase = np.angle(principal)
    period_error = omega_dt / phase - 1.0
    damping = -np.log(abs(principal)) / phase
    return period_error, damping


def main():
    print("| ωΔt | ρ∞ | local error | relative period error | numerical ζ | steps vs ρ∞ = 1 |")
    print("|---|---|---|---|---|---|")
    for omega_dt in (0.02, 0.05, 0.1, 0.16):
        reference = local_error(omega_dt, 0.01, 1.0)
        for rho_inf in (1.0, 0.9, 0.8, 0.5):
            error = local_error(omega_dt, 0.01, rho_inf)
            period_error, damping = period_and_damping(omega_dt, rho_inf)
            ratio = (error / reference) ** (1.0 / 3.0)
            print(f"| {omega_dt} | {rho_inf} | {error:.3e} | {period_error:.2e} | "
                  f"{damping:.2e} | {ratio:.2f} |")  # fmt: skip


if __name__ == "__main__":
    main()

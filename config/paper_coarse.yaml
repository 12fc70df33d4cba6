# The paper's windows and 10 s analysis window on coarse grids (4 × 3 rop, 3 × 3 efficiency),
# 2 realisations per cell, paper fidelity: 41 jobs, measured 1 h 03 min 38 s on 2 cores
# (10 s runs of 120-150 s each; docs/reproduction.md has its maps and optima).
model:                           # as config/paper.yaml (docs/reproduction.md)
  strain_measure: literal
  initial_state: straight
  damping_stiffness: 0.0
  reduced_basis: {static_corrections: [], axial_torsional_cutoff_hz: null}
simulation:
  t_final: 10.0
  t_start: 0.0
  window: fixed                  # the paper's fixed window and plain means, with the
  window_weight: uniform         # stationarity verdict on the last two 2.5 s segments
  window_length: 2.5
  step_tolerance: 3.0e-7         # c[M] alone: not converged at 3e-6 (docs/model.md, "The accuracy decision")
study:
  efficiency_window: {V0_m_per_h: [10.0, 30.0], Omega_rpm: [45.0, 60.0], n_V0: 3, n_Omega: 3}
  rop_window: {V0_m_per_h: [10.0, 40.0], Omega_rpm: [45.0, 70.0], n_V0: 4, n_Omega: 3}
  convergence_cells: [[20.0, 57.5]]
uncertainty:
  design: random                 # Monte Carlo, as the paper: its regime (straight start,
                                 # impacts) is chaotic, where a surrogate fails its check

monte_carlo:
  n_realizations: 2
  block_size: 2
verification: {n_realizations: 2}

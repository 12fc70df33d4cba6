# config/paper.yaml's verification rules at the paper's point (40 m/h, 70 rpm) alone
# (issue 31, item 3; docs/reproduction.md, "The paper regime verified"): the paper's physics
# (literal strains, straight start, 49 modes, c[M], [0, 10] s), a one-cell study whose
# realisations are the paper study's own (realisation i is the same whatever their number),
# rerun at tol/4 and tol/16, twice the basis, half and twice the mesh and the next window.
#   drillsim pipeline --cores 2 all --configfile config/paper.yaml config/paper_verification/40_70.yaml
study:
  name: paper_verification_40_70
  efficiency_window: {V0_m_per_h: [40.0, 40.0], Omega_rpm: [70.0, 70.0], n_V0: 1, n_Omega: 1}
  rop_window: {V0_m_per_h: [40.0, 40.0], Omega_rpm: [70.0, 70.0], n_V0: 1, n_Omega: 1}
  convergence_cells: [[40.0, 70.0]]
monte_carlo:
  n_realizations: 8              # the cell's Monte Carlo statistics (their half-width enters the rule)
  block_size: 4
verification:
  n_realizations: 3

# The paper's grids at the paper's resolution (section 4: the 15 x 12 efficiency grid of
# Fig. 3, the 13 x 11 rate-of-penetration grid of Figs. 4-6), t_f = 10 s from t = 0, with
# the verified physics and discretisation of config/config.yaml (objective strains, the
# resting start, 127 vectors, Rayleigh damping, step tolerance 2.5e-8), run for real in one
# sitting on 2 cores (issue 19, item 6): the deterministic maps (Figs. 3-5) and optima at
# full resolution; 2 realisations per rop cell, so the Monte Carlo means of Fig. 6 and the
# robust optimum are shown but not converged (docs/reproduction.md, "The paper's grids").
#   snakemake --cores 2 all --configfile config/paper_grids.yaml
simulation:
  t_final: 10.0                  # the paper's analysis window, s
  t_start: 0.0                   # the paper's whole window, from t = 0

study:
  efficiency_window:             # Fig. 3: V0 steps of 10/7 m/h, Omega steps of 15/11 rpm
    V0_m_per_h: [10.0, 30.0]
    Omega_rpm: [45.0, 60.0]
    n_V0: 15
    n_Omega: 12
  rop_window:                    # Figs. 4-6: 2.5 m/h x 2.5 rpm steps (not stated)
    V0_m_per_h: [10.0, 40.0]
    Omega_rpm: [45.0, 70.0]
    n_V0: 13
    n_Omega: 11
  convergence_cells: [[35.0, 60.0]]  # the paper's deterministic rop optimum

monte_carlo:
  n_realizations: 2              # the paper: 128; 16 would take 8 times the blocks' cost
  block_size: 2

verification:
  n_realizations: 2

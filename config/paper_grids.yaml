# The paper's efficiency grid at the paper's resolution (section 4, Fig. 3: 15 x 12 cells,
# V0 10-30 m/h, Omega 45-60 rpm) and its rate-of-penetration window on 4 x 3 cells
# (Figs. 4-6), t_f = 10 s from t = 0, with the verified physics and discretisation of
# config/config.yaml (objective strains, the resting start, 127 vectors, Rayleigh damping,
# step tolerance 2.5e-8); 2 realisations per rop cell (Fig. 6's means and the robust optimum
# shown, not converged). Tried for issue 19, item 6: it did not finish in one sitting on 2
# cores (1 h 50 min for 124 of the 180 cells; docs/reproduction.md, "The paper's grids at the
# paper's resolution").
#   snakemake --cores 2 all --configfile config/paper_grids.yaml
simulation:
  t_final: 10.0                  # the paper's analysis window, s
  t_start: 0.0                   # the paper's whole window, from t = 0
  window: fixed                  # the paper's fixed window and plain means, with the
  window_weight: uniform         # stationarity verdict on the last two 2.5 s segments
  window_length: 2.5

study:
  efficiency_window:             # Fig. 3: V0 steps of 10/7 m/h, Omega steps of 15/11 rpm
    V0_m_per_h: [10.0, 30.0]
    Omega_rpm: [45.0, 60.0]
    n_V0: 15
    n_Omega: 12
  rop_window:                    # Figs. 4-6 on config/paper_coarse.yaml's 4 x 3 cells (10 m/h x
    V0_m_per_h: [10.0, 40.0]     # 12.5 rpm): config/paper.yaml's 13 x 11 (2.5 m/h x 2.5 rpm; the
    Omega_rpm: [45.0, 70.0]      # paper does not state its grid) did not fit the sitting
    n_V0: 4                      # (docs/reproduction.md, "The paper's grids")
    n_Omega: 3
  convergence_cells: [[40.0, 70.0]]  # the paper's robust optimum

uncertainty:
  design: random                 # Monte Carlo, as the paper: its regime (straight start,
                                 # impacts) is chaotic, where a surrogate fails its check

monte_carlo:
  n_realizations: 2              # the paper: 128; 16 would take 8 times the blocks' cost
  block_size: 2

verification:
  # Left out of the sitting (its 5 levels x 3 runs of 10 s at one cell, 10-15 min here): the
  # discretisation is the default config's, verified at (25 m/h, 57.5 rpm) over [2, 4] s
  # (docs/model.md, "The accuracy decision"). `enabled: true` adds it.
  enabled: false
  n_realizations: 2

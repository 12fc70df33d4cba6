# The paper's grids at the paper's resolution (section 4): Fig. 3's 15 x 12 efficiency grid
# (V0 10-30 m/h in steps of 10/7, Omega 45-60 rpm in steps of 15/11) and config/paper.yaml's
# 13 x 11 rate-of-penetration grid (V0 10-40 m/h, Omega 45-70 rpm, 2.5 m/h x 2.5 rpm; the
# paper does not state its grid), with the verified physics and discretisation of
# config/config.yaml (objective strains, the resting start, 67 vectors, Rayleigh damping,
# step tolerance 3e-6, stationary windows capped at 14 s) and the stochastic design the
# per-cell check chooses: collocation (2 check points + 7 Smolyak nodes) where the check
# passes, the paper's 128 Monte Carlo realisations where it fails (issue 31, item 1;
# measured run: BENCHMARKS.md, "The paper's grids"; maps: docs/reproduction.md).
#   drillsim pipeline --cores 2 all --configfile config/paper_grids.yaml
simulation:
  t_final: 14.0                  # s: the stationary window's cap (the default's)

study:
  efficiency_window:             # Fig. 3
    V0_m_per_h: [10.0, 30.0]
    Omega_rpm: [45.0, 60.0]
    n_V0: 15
    n_Omega: 12
  rop_window:                    # Figs. 4-6
    V0_m_per_h: [10.0, 40.0]
    Omega_rpm: [45.0, 70.0]
    n_V0: 13
    n_Omega: 11
  convergence_cells: [[25.0, 50.0], [35.0, 60.0], [40.0, 70.0]]  # the paper's three optima

uncertainty:
  design: collocation            # the per-cell check decides: collocation or Monte Carlo

monte_carlo:
  n_realizations: 128            # the paper's, at a cell whose collocation check fails
  block_size: 16

verification:
  # The default config's rules (tol/4, tol/16, twice the basis, half and twice the mesh,
  # the next window) at the three convergence cells above, 3 realisations each: the
  # numerical part of every interval of the maps and optima
  enabled: true

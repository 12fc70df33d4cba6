# Tiny configuration for the tests and CI: the whole pipeline in well under a minute.
#   snakemake --cores 2 all --configfile config/tiny.yaml
# Merged over config/config.yaml (the Snakefile's configfile); only differences here.

model:
  n_elements: 40
  reduced_basis:
    n_modes: 12

simulation:
  t_final: 0.04                  # the cap of the sliding window
  t_start: 0.0
  window_length: 0.01            # four windows of 10 ms at most
  time_step: 2.0e-4
  output_stride: 10

study:
  efficiency_window:
    V0_m_per_h: [10.0, 30.0]
    Omega_rpm: [45.0, 60.0]
    n_V0: 2
    n_Omega: 2
  rop_window:
    V0_m_per_h: [10.0, 40.0]
    Omega_rpm: [45.0, 70.0]
    n_V0: 2
    n_Omega: 2
  convergence_cells: [[40.0, 45.0]]

uncertainty:
  design: random                 # the tiny study by Monte Carlo (its collocation twin:
                                 # tests/test_pipeline.py), the default config's is collocation

monte_carlo:
  n_realizations: 4
  block_size: 2

# The default study by Monte Carlo, as the paper (issue 30 made collocation the default):
# config/config.yaml's physics, grids and laws, 8 realisations of the random design per
# cell of the rop grid (monte_carlo.n_realizations; the paper: 128).
#
#   snakemake --cores 2 all --configfile config/montecarlo.yaml   # results/montecarlo/

uncertainty:
  design: random

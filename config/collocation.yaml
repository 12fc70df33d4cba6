# The default study by stochastic collocation (issue 30): config/config.yaml's physics,
# grids and laws, each cell of the rop grid from 2 check points and the 7 nodes of the
# level-1 Smolyak design on the exact laws instead of 8 Monte Carlo realisations; a cell
# whose surrogate fails its check falls back to Monte Carlo (docs/results.md "Collocation").
#
#   snakemake --cores 2 all --configfile config/collocation.yaml   # results/collocation/

uncertainty:
  design: collocation
  level: 1
  check_points: 2

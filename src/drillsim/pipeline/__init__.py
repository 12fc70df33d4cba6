"""The Snakemake pipeline's library: config checks, grids and plans, job configs and
resources, aggregation of cell files into maps, tables and convergence.

Layer 8 (imports everything below); the rules in ``workflow/`` stay thin and call it.
"""

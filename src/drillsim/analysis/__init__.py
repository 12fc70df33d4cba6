"""Reading the results: statistics, optima, sensitivity, the paper comparison, screening.

Layer 7 (imports :mod:`drillsim.uq` and below): paper section 4 (deterministic and
chance-constrained robust optima, Monte Carlo convergence) and beyond it.
"""

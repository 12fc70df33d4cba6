"""Uncertainty quantification: bit-rock laws, sampling, Monte Carlo blocks of a cell.

Layer 6 (imports :mod:`drillsim.dynamics`): paper section 3 (maximum-entropy laws of
α_BR, γ_BR, μ_BR) and the realisations of one grid cell (the work of ``drillsim cell``).
"""

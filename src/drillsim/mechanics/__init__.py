"""Nonlinear mechanics: wall shock and friction, bit-rock interaction, the force kernels.

Layer 2 (imports :mod:`drillsim.fe`): the laws of paper eqs. (5)-(7) and section 2.4 as
compiled kernels (numba) called once per iteration by the integrator, and the section
stresses of the observables (eq. 10).
"""

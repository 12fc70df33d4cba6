"""drillsim: nonlinear stochastic dynamics of horizontal drillstrings.

A reproduction of Cunha Jr, Soize & Sampaio (2015), "Robust optimization of horizontal
drillstring rate of penetration through a nonlinear stochastic dynamic model".
"""

__version__ = "0.1.0"

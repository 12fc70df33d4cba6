"""Finite elements of the drillstring: the Timoshenko element, the assembly, the reduced basis.

Layer 1 of the package (imports only :mod:`drillsim.config`): the linear structure of
paper eqs. (1)-(7) (mass, stiffness, gyroscopic and geometric matrices of the 500
elements) and the modal reduction of section 2.6.
"""

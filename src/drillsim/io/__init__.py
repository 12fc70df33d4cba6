"""Files: NetCDF model and result datasets, provenance, atomic writes.

Layer 4 (imports :mod:`drillsim.model`): what goes to disk and how; nothing here
computes physics.
"""

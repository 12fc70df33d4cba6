"""The reduced drillstring model: finite elements, reduced basis and static state together.

Layer 3 (imports :mod:`drillsim.fe`, :mod:`drillsim.mechanics`): the static equilibrium
of the pipe resting on the wall (:mod:`drillsim.model.static`) and the
:class:`~drillsim.model.build.DrillstringModel` every simulation starts from.
"""

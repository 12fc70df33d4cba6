"""Time integration of the reduced model: the compiled Newmark integrator and its driver.

Layer 5 (imports :mod:`drillsim.model`, :mod:`drillsim.mechanics`, :mod:`drillsim.io`):
paper section 2.7, with the step control and acceptance of
docs/model.md#reduced-model-and-integrator-dynamicsintegratorpy.
"""

"""drillsim: nonlinear stochastic dynamics of horizontal drillstrings.

A reproduction of Cunha Jr, Soize & Sampaio (2015), "Robust optimization of horizontal
drillstring rate of penetration through a nonlinear stochastic dynamic model".

Importing the package points numba's on-disk cache at a directory named after a hash of
the kernels' sources, the modules that define compiled functions and every drillsim
module they import (:func:`drillsim._kernel_cache.configure`): numba keys a cached
function by its own file only, so an edit of a kernel called from another file would
otherwise load stale machine code. An edit of those sources compiles once into a new
directory (an edit elsewhere, of ``plots/`` or the pipeline, compiles nothing); the
Snakemake ``model`` job does it before the simulation jobs start.
"""

from drillsim._kernel_cache import configure as _configure_kernel_cache

__version__ = "0.1.0"

KERNEL_CACHE_DIR = _configure_kernel_cache()

"""The examples in the docstrings of src/drillsim run, and importing any module is clean.

Every module of the package (but ``__main__``, which runs the command line by design) is
imported and its doctests are run, whatever way pytest is invoked. Importing the whole
package in a fresh interpreter prints nothing, writes no file, compiles no kernel (numba
compiles on first call, not on import) and leaves matplotlib on the Agg backend.
"""

from __future__ import annotations

import doctest
import importlib
import json
import os
import pkgutil
import subprocess
import sys

import pytest

import drillsim

MODULES = sorted(
    name
    for _, name, _ in pkgutil.walk_packages(drillsim.__path__, "drillsim.")
    if not name.endswith("__main__")
)


def test_every_module_is_listed():
    assert {
        "drillsim.units",
        "drillsim.mechanics.contact",
        "drillsim.plots",
        "drillsim.plots.drawing",
    } <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_doctests_of_the_module_pass(name):
    module = importlib.import_module(name)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    report = []
    for test in doctest.DocTestFinder().find(module, name):
        runner.run(test, out=report.append)
    assert runner.failures == 0, "".join(report)


IMPORT_ALL = """
import importlib, json, os, sys
names = json.loads(sys.argv[1])
for name in names:
    importlib.import_module(name)
import matplotlib, numba.core.registry
compiled = sorted(
    f"{name}.{attr}"
    for name in names
    for attr, value in vars(sys.modules[name]).items()
    if isinstance(value, numba.core.registry.CPUDispatcher) and value.signatures
)
print(json.dumps({"backend": matplotlib.get_backend().lower(), "compiled": compiled}))
"""


def test_importing_every_module_has_no_side_effect(tmp_path):
    env = dict(os.environ, MPLBACKEND="")
    env.pop("MPLBACKEND")
    out = subprocess.run(
        [sys.executable, "-c", IMPORT_ALL, json.dumps(MODULES)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stderr == ""
    report = json.loads(out.stdout)  # nothing else printed
    assert report == {"backend": "agg", "compiled": []}
    assert list(tmp_path.iterdir()) == []

"""Regenerate golden_dynamics.json (the regression values of tests/test_golden.py).

    python tests/data/make_golden_dynamics.py > tests/data/golden_dynamics.json

Run it only when a change of the numbers is intended, and say why in the commit.
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from test_golden import CASES, observables  # noqa: E402

print(json.dumps({name: observables(name) for name in CASES}, indent=1, sort_keys=True))

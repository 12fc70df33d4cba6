"""drillsim.analysis.decisions: verdicts with effect sizes (issue 20)."""

import math

import pytest

from drillsim.analysis.decisions import (
    DECISIVE,
    NOT_DECISIVE,
    NOT_DISTINGUISHABLE,
    decision,
    describe,
)
from drillsim.units import M_PER_H

RESOLUTION = 0.5 * M_PER_H


@pytest.mark.parametrize(
    "difference, low, high, expected",
    [
        (2.2e-8, 1e-8, 3e-8, NOT_DISTINGUISHABLE),  # a "decisive" p-value, a useless lead
        (1.0 * M_PER_H, 0.6 * M_PER_H, 1.4 * M_PER_H, DECISIVE),
        (1.0 * M_PER_H, -0.1 * M_PER_H, 2.1 * M_PER_H, NOT_DECISIVE),
        (1.0 * M_PER_H, 1.0 * M_PER_H, 1.0 * M_PER_H, DECISIVE),  # deterministic
        (math.nan, math.nan, math.nan, NOT_DECISIVE),  # no runner-up
    ],
)
def test_a_lead_below_the_resolution_is_not_distinguishable(difference, low, high, expected):
    assert decision(difference, low, high, RESOLUTION) == expected


def test_the_verdict_states_the_difference_its_interval_and_the_resolution():
    text = describe("E[ROP]", "m/h", M_PER_H, 2.2e-8, 1e-8, 3e-8, RESOLUTION, NOT_DISTINGUISHABLE)
    assert text.startswith(
        "not distinguishable: E[ROP] difference 7.92e-05 [3.6e-05, 0.000108] m/h"
    )
    assert "resolution of 0.5 m/h" in text

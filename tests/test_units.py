"""SI conversions at the edges and parsing of speeds given on the command line."""

import math
import re
from pathlib import Path

import pytest

from drillsim.units import KN, M_PER_H, MM, MPA, RPM, parse_speed


def test_constants():
    assert 3600 * M_PER_H == pytest.approx(1.0)
    assert 60 * RPM == pytest.approx(2 * math.pi)
    # The paper's operating points (model.md §10–11).
    assert 35 * M_PER_H == pytest.approx(7 / 720)
    assert 60 * RPM == pytest.approx(2 * math.pi)
    assert 70 * RPM == pytest.approx(7 * math.pi / 3)
    assert (650e6 / MPA, 30e3 / KN, 0.015 / MM) == (650.0, 30.0, 15.0)


@pytest.mark.parametrize(
    "text, kind, expected",
    [
        (0.0097, "V0", 0.0097),
        (1, "V0", 1.0),
        ("0.0097", "V0", 0.0097),
        ("35m/h", "V0", 35 / 3600),
        ("35 m/h", "V0", 35 / 3600),
        (" 35 M/H ", "V0", 35 / 3600),
        ("0.0097m/s", "V0", 0.0097),
        ("1e-2 m/s", "V0", 0.01),
        (6.28, "Omega", 6.28),
        ("60rpm", "Omega", 2 * math.pi),
        ("60 RPM", "Omega", 2 * math.pi),
        ("6.28rad/s", "Omega", 6.28),
        (".5 rad/s", "Omega", 0.5),
    ],
)
def test_parse_speed_to_si(text, kind, expected):
    assert parse_speed(text, kind) == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize(
    "value, kind, fragment",
    [
        ("35 km/h", "V0", "unknown unit 'km/h'"),
        ("60rpm", "V0", "unknown unit 'rpm'"),
        ("35m/h", "Omega", "unknown unit 'm/h'"),
        ("fast", "V0", "cannot read 'fast'"),
        ("", "V0", "cannot read ''"),
        ("3 4 m/h", "V0", "cannot read"),
        ("nan", "V0", "NaN"),
        (float("nan"), "Omega", "NaN"),
        ("inf rpm", "Omega", "must be finite"),
        (float("inf"), "V0", "must be finite"),
        ("0", "V0", "a speed must be positive, got 0 m/s"),
        ("-35m/h", "V0", "a speed must be positive, got -35 m/h"),
        ("-5rpm", "Omega", "a speed must be positive, got -5 rpm"),
        (-1.0, "Omega", "a speed must be positive, got -1 rad/s"),
        (True, "V0", "expected a number"),
        (None, "V0", "expected a number or a string"),
    ],
)
def test_parse_speed_errors_are_one_line_naming_the_option(value, kind, fragment):
    with pytest.raises(ValueError) as info:
        parse_speed(value, kind)
    message = str(info.value)
    assert message.startswith(f"--{kind}: "), message
    assert fragment in message and "\n" not in message


def test_option_name_and_kind_checked():
    with pytest.raises(ValueError, match=r"^--rop-speed: a speed must be positive, got 0 m/h"):
        parse_speed("0 m/h", "V0", option="--rop-speed")
    with pytest.raises(ValueError, match="kind must be one of"):
        parse_speed(1.0, "speed")


#: Conversion factors of display units written as literals (m/h, rpm, MPa, kN, mm).
_LITERAL_CONVERSIONS = re.compile(
    r"[*/]\s*3600\b|\b3600(\.0)?\s*\*"  # m/h
    r"|\b30(\.0)?\s*/\s*(np|math)\.pi|(np|math)\.pi\s*/\s*(30|60)\b"  # rpm
    r"|[*/]\s*1(\.0)?e[36]\b|\b1(\.0)?e3\s*\*|[*]\s*1(\.0)?e-3\b"  # MPa, kN, mm
)


def test_display_units_are_converted_only_through_drillsim_units():
    """SI inside; m/h, rpm, MPa, kN and mm come from drillsim.units, not from literals."""
    root = Path(__file__).resolve().parents[1]
    files = sorted((root / "src" / "drillsim").rglob("*.py"))
    files += sorted((root / "workflow" / "scripts").glob("*.py"))
    offending = [
        f"{path.relative_to(root)}:{number}: {line.strip()}"
        for path in files
        if path.name != "units.py"
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if _LITERAL_CONVERSIONS.search(line.split("#")[0])
    ]
    assert not offending, "\n".join(offending)

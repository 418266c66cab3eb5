"""Every shipped grip lies within the human joint ranges, or its description says why not (issue #19).

Reference: seed 002 Table 1.3 ("Rango de movimientos de las articulaciones"), typed in here in
degrees: thumb CMC abduction/adduction 40–50 (±50), MCP flexion/extension 60–70 (±70), IP
flexion/extension 90 (±90); index and middle MCP flexion 90, extension 20–30 (−30…90), PIP
flexion 120, DIP flexion 80 (no extension printed: 0). The set-points are read from the
description files by tomllib, not through limbsim's grip parser.
"""

import tomllib
from pathlib import Path

import pytest

import limbsim
from limbsim.control.grips import grip

TABLE_1_3 = {"thumb_cmc": (-50, 50), "thumb_mcp": (-70, 70), "thumb_ip": (-90, 90),
             "mcp": (-30, 90), "pip": (0, 120), "dip": (0, 80)}
DATA = Path(limbsim.__file__).with_name("models") / "data"
GRIPS = [(path.stem, g) for path in sorted(DATA.glob("*.toml"))
         for g in tomllib.loads(path.read_text(encoding="utf-8")).get("hand", {}).get("grip", [])]


def _outside(setpoint: dict) -> list[str]:
    """The set-points [deg] outside Table 1.3, as 'joint = value'."""
    out = []
    for joint, value in setpoint.items():
        low, high = TABLE_1_3.get(joint, TABLE_1_3.get(joint.rsplit("_", 1)[-1], (-180, 180)))
        if not low <= value <= high:
            out.append(f"{joint} = {value:g}")
    return out


def test_the_shipped_files_have_grips():
    assert {robot for robot, _ in GRIPS} == {"hand9", "arm15"} and len(GRIPS) >= 7


@pytest.mark.parametrize("robot, table", GRIPS, ids=[f"{r}-{g['name']}" for r, g in GRIPS])
def test_grip_within_the_human_ranges_or_says_why(robot, table):
    outside = _outside(table.get("setpoint", {}))
    reason = table.get("beyond_human_range", "")
    assert not outside or len(reason) > 20, f"{robot} grip {table['name']!r} beyond Table 1.3: {outside}"
    assert not reason or outside, f"{robot} grip {table['name']!r} states a reason but lies within Table 1.3"
    assert grip(limbsim.load(robot), table["name"]).beyond_human_range == reason   # the parser keeps it


def test_only_the_theses_printed_set_points_leave_the_ranges():
    """The postures limbsim chose (tip pinch, tripod, lateral) are human; the printed power grasps are not."""
    beyond = {(robot, g["name"]) for robot, g in GRIPS if _outside(g.get("setpoint", {}))}
    assert beyond == {("hand9", "power"), ("arm15", "power")}

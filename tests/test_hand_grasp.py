"""limbsim grasp and animate on a hand that is not a thesis robot (the claw of test_hand_section), and on an arm.

References: MuJoCo's own record of the free object's pose (its height above the start, its position in the
carriage's frame while lifted); the grasp supervisor's phase log.
"""

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from limbsim.cli.main import app
from grasp_record import GraspRecord
from test_hand_section import CLAW

runner = CliRunner()
PANDA = str(Path(__file__).with_name("data") / "panda.toml")


@pytest.fixture(scope="module")
def claw_grasp(tmp_path_factory):
    """One CLI run: the claw grasps, lifts and holds a 20 mm-radius, 50 g cylinder for 0.3 s in MuJoCo."""
    root = tmp_path_factory.mktemp("claw")
    (root / "claw.toml").write_text(CLAW)
    result = runner.invoke(app, ["grasp", str(root / "claw.toml"), "--object", "cylinder", "--size", "0.02",
                                 "--mass", "0.05", "--hold", "0.3", "--out", str(root / "out")])
    return root, result


def test_grasp_lifts_and_holds_the_object_on_a_written_hand(claw_grasp):
    root, result = claw_grasp
    assert result.exit_code == 0, result.output
    assert "supervisor: completed" in result.output
    assert "held [s]" in result.output and "\\[" not in result.output   # units printed literally, not escaped
    record = GraspRecord.read(root / "out")
    phases = record.phases
    assert list(phases)[:4] == ["approach", "grasping", "gripping", "lift"]
    hold, place = phases["hold"][0], phases["place"][0]
    assert record.lowest_lift(hold, place) > 0.045             # lifted 5 cm (the carriage's travel), within 5 mm
    assert record.slip(hold, place) < 2e-3                     # the object barely moves in the hand while held
    assert np.isclose(record.obj[-1, 2], record.obj[0, 2], atol=5e-3)    # put back down on its post
    assert phases["lift"][0] > phases["gripping"][0]


def test_animate_replays_the_generic_grasp_scene(claw_grasp, tmp_path):
    root, _ = claw_grasp
    out = tmp_path / "grasp.gif"
    result = runner.invoke(app, ["animate", "--replay", str(root / "out" / "grasp_mujoco.npz"), "--out", str(out),
                                 "--fps", "2", "--width", "64", "--height", "48"])
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 0


@pytest.mark.parametrize("args, message", [
    (["grasp", PANDA, "--out", "{tmp}"], "has no hand"),
    (["animate", "grasp", "--robot", PANDA, "--out", "{tmp}/x.gif"], "has no hand"),
    (["animate", "grasp", "--out", "{tmp}/x.gif"], "--robot"),
    (["grasp", "hand9", "--object", "wall", "--out", "{tmp}"], "--object"),
])
def test_commands_that_cannot_apply_say_why(tmp_path, args, message):
    result = runner.invoke(app, [a.format(tmp=tmp_path) for a in args])
    assert result.exit_code == 2 and message in result.output, result.output
    assert "Traceback" not in result.output

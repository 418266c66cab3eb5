"""The Allegro right hand of example-robot-data: import --friction, track with its simulator-tuned friction, and
the opposition grasp planned by IK on contact points, and the issue-12 headline: the imported hand holds a 5 cm,
100 g cylinder for 2 s with < 2 mm slip in MuJoCo.

References: the URDF's own <dynamics> elements (ElementTree); Pinocchio's URDF parser for the fingertip
positions of the planned posture (not limbsim's kinematics, which the planner uses); MuJoCo's own record of the
free object's pose.
"""
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from typer.testing import CliRunner

import limbsim
from limbsim.cli.main import app
from limbsim.models.hand import hand_of
from limbsim.sim.opposition import opposition_grips

from conftest import example_robot_data
from grasp_record import GraspRecord

URDF = example_robot_data("allegro_hand_description/urdf/allegro_right_hand.urdf")
runner = CliRunner()


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """The Allegro imported twice: with the file's friction (keep.toml) and with --friction drop (drop.toml)."""
    root = tmp_path_factory.mktemp("allegro")
    keep = runner.invoke(app, ["import", str(URDF), "-o", str(root / "keep.toml")])
    drop = runner.invoke(app, ["import", str(URDF), "-o", str(root / "drop.toml"), "--friction", "drop"])
    return root, keep, drop


def test_import_reports_friction_a_sampled_loop_cannot_compensate_and_drops_it_on_request(imported):
    root, keep, drop = imported
    assert keep.exit_code == 0 and drop.exit_code == 0, keep.output + drop.output
    assert "more than a 1000 Hz loop can compensate" in " ".join(keep.output.split())
    urdf_friction = [float(d.get("friction", 0)) for d in ET.parse(URDF).getroot().iter("dynamics")]
    assert max(urdf_friction) > 1.0
    assert np.allclose(limbsim.load(str(root / "keep.toml")).coulomb.max(), max(urdf_friction))
    dropped = limbsim.load(str(root / "drop.toml"))
    assert not dropped.coulomb.any() and not dropped.viscous.any()


def test_track_runs_to_completion_on_the_imported_hand_with_its_friction(imported, tmp_path):
    root, _, _ = imported
    result = runner.invoke(app, ["track", str(root / "keep.toml"), "--duration", "0.5", "--out", str(tmp_path)])
    text = " ".join(result.output.split())
    assert result.exit_code == 0, result.output        # it diverged at t = 0.081 s before
    assert "does not compensate these joints' Coulomb friction" in text
    assert "did not reach their set-point" in text       # stiction of 5-12 N·m against mN·m of control


def test_opposition_grip_puts_two_tips_on_antipodal_points_of_the_cylinder(imported):
    root, _, _ = imported
    robot = limbsim.load(str(root / "keep.toml"))
    hand = hand_of(robot)
    q_open = np.clip(robot.q_zero, robot.q_min, robot.q_max)
    radius, capsule, axis = 0.025, 0.016, np.array([0.0, 1.0, 0.0])
    pair = (hand.fingers[0].name, hand.fingers[-1].name)               # the first finger and the thumb
    best = opposition_grips(robot, hand, q_open, radius, lambda finger: capsule, axis=axis, pairs=[pair])[0]
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    q = pin.neutral(model)
    for j, name in enumerate(robot.joint_names):      # the importer writes the URDF's "joint_1.0" as joint_1_0
        q[model.joints[model.getJointId(name[:-2] + ".0")].idx_q] = best.q_contact[j]
    pin.framesForwardKinematics(model, data, q)
    a, b = (data.oMf[model.getFrameId(hand.finger(f).tip[:-6] + ".0_tip")].translation for f in best.grip.fingers)
    assert np.linalg.norm(a - b) == pytest.approx(2 * (radius + capsule), abs=1e-6)
    assert (a - b) @ best.normal == pytest.approx(2 * (radius + capsule), abs=1e-6)   # on one line through the axis
    assert abs(best.normal @ axis) < 1e-9                                                 # normals ⟂ the axis
    assert np.allclose((a + b) / 2, best.centre, atol=1e-6)
    lo, hi = robot.q_min - 1e-12, robot.q_max + 1e-12
    assert np.all((best.grip.q(robot.joint_names) >= lo) & (best.grip.q(robot.joint_names) <= hi))


@pytest.fixture(scope="module")
def allegro_grasp(imported):
    """One CLI run: the imported Allegro grasps a 5 cm, 100 g cylinder in MuJoCo, lifts it and holds it 2 s."""
    root, _, _ = imported
    result = runner.invoke(app, ["grasp", str(root / "keep.toml"), "--object", "cylinder", "--size", "0.025",
                                 "--mass", "0.1", "--hold", "2", "--out", str(root / "grasp")])
    return root, result


def test_imported_hand_holds_a_5cm_100g_cylinder_for_2s_with_under_2mm_slip(allegro_grasp):
    root, result = allegro_grasp
    assert result.exit_code == 0, result.output
    assert "supervisor: completed" in result.output
    record = GraspRecord.read(root / "grasp")
    phases = record.phases
    hold, place = phases["hold"], phases["place"]
    assert place[0] - hold[0] == pytest.approx(2.0, abs=1e-3)
    assert record.lowest_lift(hold[0], place[0]) > 0.045            # up with the carriage's 50 mm
    assert record.slip(phases["lift"][0], place[0]) < 2e-3         # the headline: < 2 mm slip in the hand
    assert np.isclose(record.obj[-1, 2], record.obj[0, 2], atol=5e-3)   # put back on its post

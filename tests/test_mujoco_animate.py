"""``limbsim animate`` and the offscreen renderer: videos that play, stills that show the scene."""

import imageio.v2 as imageio
import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

import limbsim
from limbsim.cli.main import app
from limbsim.sim.result import SimulationResult
from limbsim.viz.render import OffscreenRenderer, frame_times, gl_backend, motion_from_file, write_video

runner = CliRunner()


def _pinocchio_like_result(robot, duration=1.0, rate=100.0):
    t = np.arange(0.0, duration + 1e-9, 1.0 / rate)
    q = np.outer(np.sin(np.pi * t / duration), 0.5 * (robot.q_min + robot.q_max))
    zeros = np.zeros_like(q)
    return SimulationResult(robot=robot.name, joint_names=robot.joint_names, t=t, q=q, qd=zeros, q_ref=q,
                            qd_ref=zeros, qdd_ref=zeros, tau=zeros, meta={"plant": "pinocchio"})


def _video(path):
    reader = imageio.get_reader(path, format="FFMPEG")
    frames = [frame for frame in reader]
    reader.close()
    return frames


def test_backend_is_found():
    assert gl_backend() in ("egl", "osmesa")


def test_replay_of_a_pinocchio_result_writes_a_playable_mp4(tmp_path, hand9):
    path = _pinocchio_like_result(hand9).save_npz(tmp_path / "run.npz")
    out = tmp_path / "run.mp4"
    result = runner.invoke(app, ["animate", "--replay", str(path), "--out", str(out), "--fps", "10",
                                 "--width", "160", "--height", "128"])
    assert result.exit_code == 0, result.output
    frames = _video(out)
    assert len(frames) == len(frame_times(np.array([0.0, 1.0]), 10)) == 11
    assert frames[0].shape == (128, 160, 3)
    # The hand moves: the first and middle frames differ.
    assert np.abs(frames[0].astype(int) - frames[5].astype(int)).mean() > 0.5


def test_replay_of_a_csv_needs_the_robot(tmp_path, hand9):
    path = _pinocchio_like_result(hand9, duration=0.2).save_csv(tmp_path / "run.csv")
    result = runner.invoke(app, ["animate", "--replay", str(path), "--out", str(tmp_path / "a.gif")])
    assert result.exit_code == 2 and "robot" in result.output
    motion = motion_from_file(path, robot="hand9")
    assert motion.qpos.shape == (21, 9)


def test_replay_needs_only_times_and_joint_positions(tmp_path, hand9):
    """Hand-made files (say, from MATLAB) replay: t and q_<joint> columns, or an NPZ of t, q, robot."""
    result = _pinocchio_like_result(hand9, duration=0.2)
    reversed_joints = hand9.joint_names[::-1]
    table = np.column_stack([result.t, result.q[:, ::-1]])
    (tmp_path / "bare.csv").write_text("t," + ",".join(f"q_{j}" for j in reversed_joints) + "\n"
                                       + "\n".join(",".join(f"{v:.17g}" for v in row) for row in table) + "\n")
    np.savez(tmp_path / "bare.npz", t=result.t, q=result.q, robot="hand9")
    full = motion_from_file(result.save_npz(tmp_path / "full.npz"))
    for path, robot in [(tmp_path / "bare.csv", "hand9"), (tmp_path / "bare.npz", None)]:
        np.testing.assert_allclose(motion_from_file(path, robot=robot).qpos, full.qpos, atol=1e-15)


def test_result_files_round_trip_and_bad_ones_name_what_is_missing(tmp_path, hand9):
    result = _pinocchio_like_result(hand9, duration=0.1)
    back = SimulationResult.load_csv(result.save_csv(tmp_path / "r.csv"), robot="hand9")
    assert back.robot == "hand9" and back.joint_names == hand9.joint_names
    np.testing.assert_allclose(back.q, result.q, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(back.tau, result.tau, rtol=1e-9, atol=1e-15)
    np.savez(tmp_path / "bare.npz", t=result.t, q=result.q)
    with pytest.raises(ValueError, match=r"bare\.npz: not a limbsim result \(missing qd, .*robot"):
        SimulationResult.load_npz(tmp_path / "bare.npz")
    with pytest.raises(ValueError, match="bare.npz"):
        motion_from_file(tmp_path / "bare.npz")
    (tmp_path / "short.csv").write_text("t,q_a,q_b\n0,1,2\n")
    with pytest.raises(ValueError, match=r"short\.csv: not a limbsim result CSV"):
        SimulationResult.load_csv(tmp_path / "short.csv")
    text = (tmp_path / "r.csv").read_text().replace("tau_middle_mcp", "torque_middle_mcp", 1)
    (tmp_path / "renamed.csv").write_text(text)
    with pytest.raises(ValueError, match=r"renamed\.csv: column \d+ is 'torque_middle_mcp', expected 'tau_middle_mcp'"):
        SimulationResult.load_csv(tmp_path / "renamed.csv")
    with pytest.raises(ValueError, match=r"no q columns for joints .* of robot 'arm15'"):
        motion_from_file(tmp_path / "r.csv", robot="arm15")


@pytest.mark.parametrize("fps", [0, -1.0, float("nan")])
def test_write_video_needs_a_positive_frame_rate(tmp_path, fps):
    with pytest.raises(ValueError, match="fps must be finite and > 0"):
        write_video(tmp_path / "a.gif", [np.zeros((8, 8, 3), np.uint8)], fps)
    assert not (tmp_path / "a.gif").exists()


def test_scene_animation_with_stills(tmp_path):
    out, stills = tmp_path / "grasp.gif", tmp_path / "stills"
    result = runner.invoke(app, ["animate", "hand9_grasp", "--quick", "--out", str(out), "--fps", "2",
                                 "--width", "96", "--height", "64", "--stills", str(stills)])
    assert result.exit_code == 0, result.output
    gif = imageio.mimread(out)
    assert gif[0].shape[:2] == (64, 96) and len(gif) >= 10
    assert len(list(stills.glob("*.png"))) == 7


@pytest.mark.parametrize("args, option", [
    (["hand9_grasp", "--out", "x.avi"], "--out"),
    (["juggling", "--out", "x.mp4"], "SCENE"),
    (["--out", "x.mp4"], "SCENE"),
    (["hand9_grasp", "--out", "x.mp4", "--camera", "fisheye"], "--camera"),
    (["--replay", "missing.npz", "--out", "x.mp4"], "--replay"),
])
def test_bad_input_names_the_argument(args, option):
    result = runner.invoke(app, ["animate", *args])
    assert result.exit_code == 2 and option in result.output


def test_renderer_sees_an_object_where_it_is():
    """A red sphere in front of the camera fills the image centre; moved away, it does not."""
    xml = ("<mujoco><visual><global offwidth='64' offheight='64'/></visual><worldbody><light pos='0 0 2'/>"
           "<body name='b'><freejoint/><geom type='sphere' size='.1' rgba='1 0 0 1'/></body></worldbody></mujoco>")
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    with OffscreenRenderer(model, 64, 64, camera="front", lookat=(0, 0, 0), distance=1.0) as renderer:
        mujoco.mj_forward(model, data)
        centred = renderer.render(data)
        data.qpos[:3] = (5.0, 0.0, 0.0)
        mujoco.mj_forward(model, data)
        away = renderer.render(data)
    assert centred[32, 32, 0] > 100 and centred[32, 32, 1] < 60
    assert away[32, 32, 0] < 60

"""The exported URDF, read back by Pinocchio's URDF parser, is the same robot."""

import numpy as np
import pinocchio as pin

from limbsim.models.urdf import export_urdf


def test_urdf_round_trip_same_poses_and_mass_matrix(robot, rng, tmp_path):
    path = export_urdf(robot, tmp_path / f"{robot.name}.urdf")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    assert model.nq == robot.n
    # the parser may order joints differently: map by name
    order = [model.idx_qs[model.getJointId(f"{name}_joint")] for name in robot.joint_names]
    frames = [f.name for f in robot.description.frames]
    for _ in range(20):
        q = robot.random_configuration(rng)
        qu = np.zeros(model.nq)
        qu[order] = q
        pin.framesForwardKinematics(model, data, qu)
        for name in frames:
            np.testing.assert_allclose(data.oMf[model.getFrameId(name)].homogeneous, robot.frame_pose(q, name),
                                       atol=1e-9)
        M = pin.crba(model, data, qu)[np.ix_(order, order)]
        # URDF has no rotor inertia: add the armature back (docs/model-format.md)
        np.testing.assert_allclose(M + np.diag(robot.rotor_inertia), robot.mass_matrix(q), atol=1e-9, rtol=0)
    np.testing.assert_allclose(model.lowerPositionLimit[order], robot.q_min)
    np.testing.assert_allclose(model.upperPositionLimit[order], robot.q_max)


def test_export_leaves_nothing_half_written(hand9, tmp_path):
    export_urdf(hand9, tmp_path / "a.urdf")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.urdf"]


def test_written_files_get_the_umask_mode_not_mkstemp_0600(hand9, tmp_path):
    import os
    import stat

    from limbsim.io import atomic_write_text

    mask = os.umask(0o022)
    os.umask(mask)
    expected = 0o666 & ~mask
    assert expected != 0o600  # the usual umasks (022, 002) make the check meaningful
    for path in (export_urdf(hand9, tmp_path / "a.urdf"), atomic_write_text(tmp_path / "b.txt", "x")):
        assert stat.S_IMODE(path.stat().st_mode) == expected

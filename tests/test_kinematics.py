"""Jacobians against finite differences; inverse kinematics (damped least squares and closed form)."""

import numpy as np
import pinocchio as pin
import pytest

import limbsim


def tips(robot):
    return list(robot.description.leaves)


def fd_twist_world_aligned(robot, q, frame, h=1e-6):
    """Central differences of frame_pose: linear rows from the position, angular from log3 of R⁻ᵀR⁺."""
    J = np.zeros((6, robot.n))
    for k in range(robot.n):
        dq = np.zeros(robot.n)
        dq[k] = h
        Tp, Tm = robot.frame_pose(q + dq, frame), robot.frame_pose(q - dq, frame)
        J[:3, k] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, k] = Tm[:3, :3] @ pin.log3(Tm[:3, :3].T @ Tp[:3, :3]) / (2 * h)
    return J


def test_fingertip_jacobians_match_finite_differences(robot, rng):
    for _ in range(10):
        q = robot.random_configuration(rng)
        for frame in tips(robot):
            J = robot.jacobian(q, frame, "world_aligned")
            np.testing.assert_allclose(J, fd_twist_world_aligned(robot, q, frame), atol=1e-6)
            # the local Jacobian is the same twist in the frame's axes
            R = robot.frame_pose(q, frame)[:3, :3]
            Jl = robot.jacobian(q, frame, "local")
            np.testing.assert_allclose(np.vstack([R @ Jl[:3], R @ Jl[3:]]), J, atol=1e-12)
            # the world (spatial) Jacobian: v_origin = v_world + ω × p
            Jw = robot.jacobian(q, frame, "world")
            p = robot.frame_pose(q, frame)[:3, 3]
            np.testing.assert_allclose(Jw[:3] - np.cross(p, Jw[3:].T).T, J[:3], atol=1e-12)


def test_point_jacobian_matches_finite_differences(robot, rng):
    frame = tips(robot)[0]
    parent = robot.description.frame(frame).antecedent
    point = np.array([0.01, 0.004, -0.003])
    for _ in range(5):
        q = robot.random_configuration(rng)
        Jp = robot.point_jacobian(q, parent, point)
        fd = np.zeros_like(Jp)
        for k in range(robot.n):
            dq = np.zeros(robot.n)
            dq[k] = 1e-6
            pp = robot.frame_pose(q + dq, parent) @ np.r_[point, 1]
            pm = robot.frame_pose(q - dq, parent) @ np.r_[point, 1]
            fd[:, k] = (pp[:3] - pm[:3]) / 2e-6
        np.testing.assert_allclose(Jp, fd, atol=1e-6)


@pytest.mark.parametrize("reference", ["nowhere", "WORLD"])
def test_bad_reference_is_named(hand9, reference):
    with pytest.raises(ValueError, match="reference"):
        hand9.jacobian(hand9.q_zero, "middle_tip", reference)


def test_bad_inputs_name_the_argument(hand9):
    with pytest.raises(ValueError, match=r"q must have shape \(9,\)"):
        hand9.frame_pose(np.zeros(3), "middle_tip")
    with pytest.raises(ValueError, match="q contains NaN"):
        hand9.frame_pose(np.full(9, np.nan), "middle_tip")
    with pytest.raises(ValueError, match="unknown frame 'pinky_tip'"):
        hand9.frame_pose(hand9.q_zero, "pinky_tip")
    with pytest.raises(ValueError, match="qd"):
        hand9.inverse_dynamics(hand9.q_zero, np.ones(8), hand9.q_zero)
    with pytest.raises(ValueError, match="point"):
        hand9.point_jacobian(hand9.q_zero, "middle_dip", [0, 0])


def test_inverse_kinematics_reaches_reachable_targets(robot, rng):
    for frame in tips(robot):
        for _ in range(3):
            q_goal = robot.random_configuration(rng)
            target = robot.frame_pose(q_goal, frame)[:3, 3]
            res = robot.inverse_kinematics(frame, target)
            assert res.success, res
            np.testing.assert_allclose(robot.frame_pose(res.q, frame)[:3, 3], target, atol=1e-9)
            assert np.all(res.q >= robot.q_min - 1e-12) and np.all(res.q <= robot.q_max + 1e-12)


def test_inverse_kinematics_full_pose(hand9, rng):
    q_goal = hand9.random_configuration(rng)
    target = hand9.frame_pose(q_goal, "thumb_tip")
    res = hand9.inverse_kinematics("thumb_tip", target, q0=q_goal + 0.2)
    assert res.success
    np.testing.assert_allclose(hand9.frame_pose(res.q, "thumb_tip"), target, atol=1e-8)


def test_unreachable_target_reports_failure_without_raising(hand9):
    res = hand9.inverse_kinematics("middle_tip", [0.0, 0.0, 0.5])  # 0.5 m from a 0.123 m finger
    assert not res.success
    assert res.residual > 0.3
    assert res.iterations <= 5 * 500
    with pytest.raises(ValueError, match="target"):
        hand9.inverse_kinematics("middle_tip", [0.0, 0.1])


@pytest.mark.parametrize("kwargs, name", [(dict(target=["a", "b", "c"]), "target"),
                                          (dict(target=[0.0, 0.0, np.nan]), "target"),
                                          (dict(max_iterations=0), "max_iterations"),
                                          (dict(restarts=-1), "restarts")])
def test_inverse_kinematics_bad_arguments_are_named(hand9, kwargs, name):
    kwargs = {"target": [0.0, 0.0, 0.1], **kwargs}
    with pytest.raises(ValueError, match=name):
        hand9.inverse_kinematics("middle_tip", **kwargs)


def test_inverse_kinematics_restarts_bound_the_starts(hand9):
    for restarts in (0, 2):
        res = hand9.inverse_kinematics("middle_tip", [0.0, 0.0, 0.5], restarts=restarts)
        assert f"after {restarts + 1} start(s)" in res.message


@pytest.mark.parametrize("finger", ["middle", "index"])
def test_planar_closed_form_inverse_gives_both_solutions(hand9, finger, rng):
    names = [f"{finger}_mcp", f"{finger}_pip", f"{finger}_dip"]
    idx = [hand9.joint_index(n) for n in names]
    for _ in range(20):
        q = hand9.random_configuration(rng)
        target = hand9.frame_pose(q, f"{finger}_tip")[:3, 3]
        phi = q[idx].sum()
        sol = hand9.planar_finger_ik(finger, target, phi)
        assert sol.reachable and sol.solutions.shape == (2, 3)
        found = False
        for s in sol.solutions:
            qs = q.copy()
            qs[idx] = s
            np.testing.assert_allclose(hand9.frame_pose(qs, f"{finger}_tip")[:3, 3], target, atol=1e-12)
            found |= np.allclose(np.angle(np.exp(1j * (s - q[idx]))), 0, atol=1e-9)
        assert found, "the configuration that produced the target is one of the two solutions"


def test_planar_inverse_flags_unreachable(hand9):
    assert not hand9.planar_finger_ik("middle", [0, 0, 0.3], 0.0).reachable
    assert not hand9.planar_finger_ik("index", [0.05, 0.0, 0.1], 0.0).reachable  # off the index plane x = R5
    with pytest.raises(ValueError, match="thumb"):
        hand9.planar_finger_ik("thumb", [0, 0, 0.1], 0.0)


def test_frame_poses_covers_every_frame(robot):
    poses = robot.frame_poses(robot.q_zero)
    assert set(poses) == set(robot.frame_names)
    for name in robot.frame_names[1:4]:
        np.testing.assert_allclose(poses[name], robot.frame_pose(robot.q_zero, name))


def test_load_errors():
    with pytest.raises(FileNotFoundError, match="neither a shipped robot"):
        limbsim.load("no_such_robot")


def test_printed_theta3_formula_is_wrong():
    """Erratum 4: atan2(±√(1 − C²), C²) (as printed) is not an angle whose cosine is C; atan2(±√(1 − C²), C) is."""
    for c in (-0.7, 0.2, 0.5, 0.9):
        assert not np.isclose(np.cos(np.arctan2(np.sqrt(1 - c * c), c * c)), c)
        assert np.isclose(np.cos(np.arctan2(np.sqrt(1 - c * c), c)), c)
    assert np.sqrt(4 - 0.5**2) > 1  # the index's printed √(4 − C²) exceeds 1: no sine is that large


def test_leaves_are_the_fingertips(robot):
    assert set(robot.description.leaves) == {"middle_tip", "index_tip", "thumb_tip"}


def test_random_configuration_takes_a_seed_and_stays_within_limits(robot):
    q = robot.random_configuration(7)
    np.testing.assert_array_equal(q, robot.random_configuration(np.random.default_rng(7)))
    assert np.all((robot.q_min <= q) & (q <= robot.q_max))

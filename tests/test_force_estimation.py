"""τ = Jᵀ F at tips and phalanx points (virtual work, Newton–Euler) and the damped force estimate."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import limbsim
from limbsim.dynamics.force_estimation import estimate_forces, estimation_map, jacobian_transpose_torque
from limbsim.dynamics.rigid_body import PointForce

HAND = limbsim.load("hand9")
angles = st.lists(st.floats(0.1, 1.2), min_size=9, max_size=9).map(np.array)
forces = st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3).map(np.array)
CASES = [("middle_tip", (0.0, 0.0, 0.0)), ("index_pip", (0.018, 0.0, 0.0)), ("thumb_tip", (0.0, 0.0, 0.0)),
         ("thumb_mcp", (0.02, 0.0, 0.0))]


def _point(q, frame, local):
    pose = HAND.frame_pose(q, frame)
    return pose[:3, :3] @ np.asarray(local) + pose[:3, 3]


@settings(max_examples=15, deadline=None)
@given(angles, forces)
def test_jacobian_transpose_matches_virtual_work(q, force):
    """τ_j = Fᵀ ∂p/∂q_j by central differences of the contact point's position (eqs 2.20–2.23, B.11)."""
    for frame, local in CASES:
        tau = jacobian_transpose_torque(HAND, q, [PointForce(frame, force, local)])
        h = 1e-6
        for j in range(HAND.n):
            dq = np.zeros(HAND.n)
            dq[j] = h
            dp = (_point(q + dq, frame, local) - _point(q - dq, frame, local)) / (2 * h)
            assert tau[j] == pytest.approx(force @ dp, abs=1e-8)


@settings(max_examples=10, deadline=None)
@given(angles, forces, forces)
def test_several_contacts_add_and_match_newton_euler(q, fa, fb):
    """B.11 for two contacts on one finger equals the torque change of RNEA under those forces on the robot."""
    contacts = [PointForce("middle_mcp", fa, (0.02, 0, 0)), PointForce("middle_tip", fb)]
    tau = jacobian_transpose_torque(HAND, q, contacts)
    parts = sum(jacobian_transpose_torque(HAND, q, [c]) for c in contacts)
    assert tau == pytest.approx(parts, abs=1e-12)
    zero = np.zeros(HAND.n)
    on_robot = [PointForce(c.frame, -np.asarray(c.force), c.point) for c in contacts]
    rnea = HAND.inverse_dynamics(q, zero, zero, f_ext=on_robot) - HAND.inverse_dynamics(q, zero, zero)
    assert rnea == pytest.approx(tau, abs=1e-10)


@settings(max_examples=15, deadline=None)
@given(angles, forces)
def test_estimate_recovers_forces_in_the_range_and_flags_the_rest(q, force):
    # Thumb: a spatial finger, Jᵀ invertible away from singularities — every component comes back.
    tau = jacobian_transpose_torque(HAND, q, [PointForce("thumb_tip", force)])
    est = estimate_forces(HAND, q, tau, [("thumb_tip", (0, 0, 0))], damping=0.0)
    if est.reliable:
        assert est.force[0] == pytest.approx(force, abs=1e-8)
        assert est.unobservable.shape[0] == 0 and est.consistent
    # Middle: planar, f_x produces no torque (eq 2.47) — it is flagged, the rest is recovered.
    tau = jacobian_transpose_torque(HAND, q, [PointForce("middle_tip", force)])
    est = estimate_forces(HAND, q, tau, [("middle_tip", (0, 0, 0))], damping=0.0)
    assert est.unobservable.shape == (1, 3) and abs(est.unobservable[0] @ [1, 0, 0]) == pytest.approx(1.0)
    assert est.force[0][1:] == pytest.approx(force[1:], abs=1e-8) and est.force[0][0] == 0.0
    assert est.consistent
    # Three torques, two force components: a torque pattern no tip force makes is left as residual.
    J = HAND.point_jacobian(q, "middle_tip", (0, 0, 0))[:, :3]
    outside = np.linalg.svd(J.T)[0][:, -1]      # orthogonal to the range of Jᵀ
    tau_bad = tau.copy()
    tau_bad[:3] += 0.01 * outside
    bad = estimate_forces(HAND, q, tau_bad, [("middle_tip", (0, 0, 0))], damping=0.0)
    assert not bad.consistent and np.linalg.norm(bad.residual) == pytest.approx(0.01, rel=1e-6)


def test_estimate_is_flagged_and_bounded_near_the_extended_singularity():
    q = np.zeros(9)
    q[:3] = [1e-4, 1e-4, 1e-4]                # middle finger almost straight: f_z barely produces torque
    tau = np.zeros(9)
    tau[:3] = [0.0, 0.0, 1e-4]
    damped = estimate_forces(HAND, q, tau, [("middle_tip", (0, 0, 0))], damping=1e-3)
    plain = estimate_forces(HAND, q, tau, [("middle_tip", (0, 0, 0))], damping=0.0)
    assert not damped.reliable
    assert np.abs(damped.force).max() < np.abs(plain.force).max()   # damping keeps the estimate bounded


def test_estimation_map_is_the_projection_for_planar_fingers():
    q = np.radians([30, 40, 20, 30, 40, 20, 30, 10, 10])
    M = estimation_map(HAND, q, "index_tip", damping=0.0)
    assert M == pytest.approx(np.diag([0.0, 1.0, 1.0]), abs=1e-9)
    assert estimation_map(HAND, q, "thumb_tip", damping=0.0) == pytest.approx(np.eye(3), abs=1e-9)


def test_estimate_rejects_a_non_numeric_tau_naming_it():
    with pytest.raises(ValueError, match="tau must be an array of numbers"):
        estimate_forces(HAND, HAND.q_zero, "abc", [("middle_tip", (0, 0, 0))])


def test_jacobian_estimation_map_is_estimation_map():
    from limbsim.dynamics.force_estimation import finger_joints, jacobian_estimation_map
    q = np.radians([30, 40, 20, 30, 40, 20, 30, 10, 10])
    for frame, local in CASES:
        J = HAND.point_jacobian(q, frame, local)[:, finger_joints(HAND, q, frame, local)]
        for damping in (0.0, 1e-3):
            assert np.array_equal(jacobian_estimation_map(J, damping), estimation_map(HAND, q, frame, local, damping=damping))


@pytest.mark.parametrize("name", ["hand9", "arm15"])
def test_point_joints_are_the_moving_columns_at_any_generic_posture(name):
    # ExplicitForceControl reads the estimate through point_joints instead of the non-zero
    # columns at the current q: the two agree away from exact alignments.
    from limbsim.dynamics.force_estimation import finger_joints, point_joints
    robot = limbsim.load(name)
    rng = np.random.default_rng(3)
    lo, hi = np.nan_to_num(robot.q_min, nan=-1.0), np.nan_to_num(robot.q_max, nan=1.0)
    tips = [f for f in ("middle_tip", "index_tip", "thumb_tip")] + [frame for frame, _ in CASES]
    for _ in range(20):
        q = rng.uniform(lo, hi)
        for frame in tips:
            assert np.array_equal(point_joints(robot, frame), finger_joints(robot, q, frame))
    assert np.array_equal(point_joints(robot, "thumb_mcp", (0.02, 0.0, 0.0)),
                          finger_joints(robot, rng.uniform(lo, hi), "thumb_mcp", (0.02, 0.0, 0.0)))

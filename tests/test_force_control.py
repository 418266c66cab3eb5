"""Explicit and hybrid force control: the laws against closed forms, a real contact, bumpless switching."""

import numpy as np
import pytest

import limbsim
from limbsim.contact import ContactModel, fingertip
from limbsim.contact.scenarios import _walls_at_tips, pressing_directions
from limbsim.control import ComputedTorque
from limbsim.control.force import ExplicitForceControl, HybridForcePosition, force_profile, selection_switch
from limbsim.control.trajectory import Reference, hold
from limbsim.sim import simulate

HAND = limbsim.load("hand9")
Q = np.radians([20, 30, 20, 30, 40, 20, 30, 10, 10])
REF = Reference(Q, 0 * Q, 0 * Q)


@pytest.mark.parametrize("kfp", [1.0, 200.0, 9e4])
def test_command_estimate_loop_has_the_closed_form_error(kfp):
    """PI without feed-forward, estimate from the command: f = K_fp M (f_r − f) + I, so e = f_r / (1 + K_fp) at t = 0."""
    f_r = np.array([[0.0, -0.8, 0.3]])
    ctrl = ExplicitForceControl(HAND, [("index_tip", (0, 0, 0))], f_r, law="PI", kfp=kfp, kfi=10.0,
                                measurement="command", compensate_gravity=False, estimator_damping=0.0)
    tau = ctrl.torque(0.0, Q, 0 * Q, REF)
    error = f_r - ctrl.last_measured
    assert error[0, 1:] == pytest.approx(f_r[0, 1:] / (1 + kfp), rel=1e-9)
    J = HAND.point_jacobian(Q, "index_tip", (0, 0, 0))
    assert tau == pytest.approx(J.T @ ctrl.last_command[0], abs=1e-14)


def test_active_damping_opposes_the_tip_velocity():
    ctrl = ExplicitForceControl(HAND, [("middle_tip", (0, 0, 0))], [[0, 0, 0]], law="P", kfp=0.0, kv=2.0,
                                measurement="command", compensate_gravity=False, estimator_damping=0.0)
    qd = np.zeros(9)
    qd[:3] = [1.0, 0.5, 0.2]
    ctrl.torque(0.0, Q, qd, REF)
    v = HAND.point_jacobian(Q, "middle_tip", (0, 0, 0)) @ qd
    assert ctrl.last_command[0] == pytest.approx(-2.0 * v)    # eq 2.10's −K_v Ẋ (2.14 prints +)


def test_p_force_control_on_a_contact_reaches_the_set_point():
    """Eq 2.10 with gravity compensation on the contact model: static equilibrium gives f = f_r exactly."""
    q0 = np.radians([0, 0, 0, 30, 40, 20, 0, 0, 0])
    direction = pressing_directions(HAND, q0)["index"]
    contact = ContactModel(HAND, [fingertip(HAND, "index")], _walls_at_tips(HAND, q0, {"index": direction}, ["index"]))
    ctrl = ExplicitForceControl(HAND.copy(), [("index_tip", (0, 0, 0))], [0.5 * direction], law="P", kfp=1.0,
                                kv=1.0, sensor=contact.sensor(["index_tip"]))
    simulate(HAND, ctrl, hold(q0, 0.1), 0.1, control_rate=10000.0, step=1e-4, external_forces=contact)
    assert ctrl.last_measured[0] == pytest.approx(0.5 * direction, abs=2e-3)


def test_force_profile_is_a_smooth_rise():
    prof = force_profile([[0.0, 1.0, 2.0]], rise_time=0.5, start=0.1)
    assert prof.evaluate(0.0).q.tolist() == [0.0, 0.0, 0.0]
    assert prof.evaluate(1.0).q.tolist() == [0.0, 1.0, 2.0]
    assert np.abs(prof.evaluate([0.1, 0.6]).qd).max() == 0.0   # at rest at both ends


def test_hybrid_switch_is_bumpless():
    """Across a smooth switch of S the torque moves continuously from the position to the force loop."""
    ctc = ComputedTorque(HAND, kp=1e4, kv=200.0)
    fc = ExplicitForceControl(HAND, [("middle_tip", (0, 0, 0))], [[0.0, -1.0, 0.0]], measurement="command")
    S = selection_switch(9, [0, 1, 2], switch_time=0.1, blend_time=0.02)
    hybrid = HybridForcePosition(ctc, fc, S)
    ref = Reference(Q + 0.01, 0 * Q, 0 * Q)
    times = np.arange(0.0, 0.2, 1e-3)
    taus = np.array([hybrid.torque(t, Q, 0 * Q, ref) for t in times])
    assert taus[0] == pytest.approx(ctc.torque(0.0, Q, 0 * Q, ref))
    assert taus[-1][:3] == pytest.approx(fc.torque(0.2, Q, 0 * Q, ref)[:3])
    jumps = np.abs(np.diff(taus, axis=0)).max(axis=0)
    total = np.abs(taus[-1] - taus[0])
    assert np.all(jumps[:3] <= 0.1 * total[:3] + 1e-12)   # no step: at most a tenth of the change per ms


def test_the_force_control_doc_example_runs():
    """docs/force-control.md's example runs and prints what it says."""
    import contextlib
    import io
    import pathlib
    import re

    doc = pathlib.Path(__file__).parents[1] / "docs" / "force-control.md"
    code = re.search(r"```python\n(.*?)```", doc.read_text(), re.S).group(1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, str(doc), "exec"), {})
    lines = out.getvalue().splitlines()
    assert lines[0].endswith("True") and "-0.5" in lines[1] and lines[2].startswith("completed")


def test_cartesian_hybrid_position_loop_never_accelerates_along_the_force_direction():
    """With the Cartesian selection, the position part's tip acceleration along d = f_r/|f_r| is zero."""
    ctc = ComputedTorque(HAND, kp=1e4, kv=200.0)
    f_r = np.array([[0.0, -0.6, 0.8]])
    fc = ExplicitForceControl(HAND, [("middle_tip", (0, 0, 0))], f_r, measurement="command", compensate_gravity=False)
    hybrid = HybridForcePosition(ctc, fc, np.zeros(9), cartesian=True)
    qd = np.full(9, 0.0)
    ref = Reference(Q + 0.05, np.full(9, 0.3), np.full(9, 2.0))      # a position error in every direction
    tau = hybrid.torque(0.0, Q, qd, ref)
    d = f_r[0] / np.linalg.norm(f_r[0])
    J = HAND.point_jacobian(Q, "middle_tip", (0, 0, 0))
    position_part = tau - J.T @ d * (d @ fc.last_command[0])
    qdd = HAND.forward_dynamics(Q, qd, position_part)
    assert d @ J @ qdd == pytest.approx(0.0, abs=1e-9)
    assert np.linalg.norm(J @ qdd) > 1.0                           # it does move the tip across d


@pytest.mark.parametrize("build, argument", [
    (lambda: force_profile([[0.0, 1.0, 0.0]], 1.0, initial=[1.0, 2.0]), "initial"),
    (lambda: ExplicitForceControl(HAND, [("index_tip", (0, 0, 0))], [[0.0, 1.0]], measurement="command"),
     "force_reference"),
    (lambda: ExplicitForceControl(HAND, [("index_tip", (0, 0))], [[0.0, 1.0, 0.0]], measurement="command"),
     "points"),
    (lambda: selection_switch(9, [12], 1.0, 0.1), "joints"),
])
def test_bad_arguments_raise_a_value_error_naming_them(build, argument):
    with pytest.raises(ValueError, match=argument):
        build()


@pytest.mark.parametrize("law", ["P", "PI"])
def test_command_estimate_is_the_estimation_map_at_the_current_posture(law):
    # The controller reads M from its own Jacobian columns (point_joints); it must be the map
    # estimation_map builds from scratch at q, with the joints that move the point at q.
    from limbsim.dynamics.force_estimation import estimation_map
    points = [("middle_tip", (0.0, 0.0, 0.0)), ("thumb_mcp", (0.02, 0.0, 0.0))]
    f_r = np.array([[0.0, -1.0, 0.3], [0.2, -0.5, 0.1]])
    ctrl = ExplicitForceControl(HAND, points, f_r, law=law, kfp=[0.5, 1.0, 2.0], kfi=3.0, kv=0.1,
                                measurement="command", compensate_gravity=False)
    rng = np.random.default_rng(5)
    integral = np.zeros((2, 3))
    for tick in range(5):
        q, qd = rng.uniform(0.1, 1.2, 9), rng.normal(0.0, 0.5, 9)
        tau = ctrl.torque(0.01 * tick, q, qd, Reference(q, 0 * q, 0 * q))
        Js = [HAND.point_jacobian(q, f, p) for f, p in points]
        expected = np.zeros(9)
        for i, ((frame, p), J) in enumerate(zip(points, Js)):
            M = estimation_map(HAND, q, frame, p, damping=ctrl.estimator_damping)
            base = (f_r[i] if law == "P" else 0.0) - ctrl.kv[i] * (J @ qd)
            f = np.linalg.solve(np.eye(3) + ctrl.kfp[i][:, None] * M, base + integral[i] + ctrl.kfp[i] * f_r[i])
            np.testing.assert_allclose(ctrl.last_measured[i], M @ f, rtol=0, atol=1e-12)
            if law == "PI" and tick > 0:
                integral[i] += ctrl.kfi[i] * (f_r[i] - M @ f) * 0.01
            expected += J.T @ f
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-10)

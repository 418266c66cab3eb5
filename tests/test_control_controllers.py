"""Controllers: computed torque against inverse dynamics, PID anti-windup, perturbed models."""

import numpy as np
import pytest

import limbsim
from limbsim.control import PID, ComputedTorque, PDGravity, Reference, perturbed_model


def test_computed_torque_is_inverse_dynamics_at_the_outer_loop_acceleration(hand9, rng):
    kp, kv = rng.uniform(10, 100, 9), rng.uniform(1, 10, 9)
    q, qd = hand9.random_configuration(rng), rng.normal(size=9)
    ref = Reference(hand9.random_configuration(rng), rng.normal(size=9), rng.normal(size=9))
    expected_w = {
        "tracking": ref.qdd + kv * (ref.qd - qd) + kp * (ref.q - q),
        "pd": kv * (ref.qd - qd) + kp * (ref.q - q),
        "pd_damping": kp * (ref.q - q) - kv * qd,
    }
    for law, w in expected_w.items():
        tau = ComputedTorque(hand9, kp, kv, law=law).torque(0.0, q, qd, ref)
        # Independent route: τ = A(q) w + C q̇ + g (CRBA and the Coriolis matrix, not RNEA).
        by_matrices = hand9.mass_matrix(q) @ w + hand9.coriolis_matrix(q, qd) @ qd + hand9.gravity(q)
        np.testing.assert_allclose(tau, by_matrices, rtol=1e-9, atol=1e-12)


def test_perturbed_model_scales_the_mass_matrix_and_drops_friction(hand9, rng):
    desc = hand9.description
    import dataclasses

    frames = tuple(dataclasses.replace(f, viscous=0.01, coulomb=0.002) if f.is_joint else f for f in desc.frames)
    rough = limbsim.Robot(dataclasses.replace(desc, frames=frames))
    model = perturbed_model(rough, inertia_scale=0.8, friction=False)
    q = rough.random_configuration(rng)
    np.testing.assert_allclose(model.mass_matrix(q), 0.8 * rough.mass_matrix(q), rtol=1e-12)
    np.testing.assert_allclose(model.gravity(q), 0.8 * rough.gravity(q), rtol=1e-12, atol=1e-15)
    assert not model.viscous.any() and not model.coulomb.any()
    with pytest.raises(ValueError, match="inertia_scale"):
        perturbed_model(rough, inertia_scale=0.0)


def test_pid_anti_windup_bounds_the_integral_under_saturation():
    kp, kv, ki, tau_max, dt = 50.0, 2.0, 400.0, 1.0, 1e-3
    clamped = PID(kp, kv, ki, n=2, tau_max=tau_max)
    free = PID(kp, kv, ki, n=2)
    q, qd = np.zeros(2), np.zeros(2)
    ref = Reference(np.array([0.5, -0.5]), np.zeros(2), np.zeros(2))  # an unreachable goal: constant error
    for k in range(5000):
        tau = clamped.torque(k * dt, q, qd, ref)
        free.torque(k * dt, q, qd, ref)
        assert np.all(np.abs(tau) <= tau_max)
    e = ref.q - q
    bound = tau_max + np.abs(kp * e) + ki * np.abs(e) * dt
    assert np.all(np.abs(ki * clamped.integral) <= bound)
    np.testing.assert_allclose(free.integral, e * 4999 * dt)  # without limits it winds up linearly
    clamped.reset()
    assert not clamped.integral.any()


def test_pid_integral_removes_the_steady_error_of_a_constant_load():
    # One joint, unit inertia, a constant load torque of 2 N·m; Euler-integrated here, independent of the simulator.
    pid = PID(kp=100.0, kv=20.0, ki=200.0, n=1)
    q, qd, dt = np.zeros(1), np.zeros(1), 1e-3
    ref = Reference(np.array([1.0]), np.zeros(1), np.zeros(1))
    for k in range(20000):
        qdd = pid.torque(k * dt, q, qd, ref) - 2.0
        qd = qd + dt * qdd
        q = q + dt * qd
    assert abs(q[0] - 1.0) < 1e-6


def test_pd_gravity_holds_a_posture_at_rest(hand9, rng):
    q = hand9.random_configuration(rng)
    ctrl = PDGravity(hand9, kp=5.0, kv=0.5)
    tau = ctrl.torque(0.0, q, np.zeros(9), Reference(q, np.zeros(9), np.zeros(9)))
    np.testing.assert_allclose(tau, hand9.inverse_dynamics(q, np.zeros(9), np.zeros(9)), atol=1e-15)


def test_gains_are_validated(hand9):
    with pytest.raises(ValueError, match="kp"):
        ComputedTorque(hand9, kp=-1.0, kv=1.0)
    with pytest.raises(ValueError, match="kv"):
        ComputedTorque(hand9, kp=1.0, kv=np.ones(3))
    with pytest.raises(ValueError, match="law"):
        ComputedTorque(hand9, kp=1.0, kv=1.0, law="eq3.7")
    with pytest.raises(ValueError, match="tau_max"):
        PID(1.0, 1.0, 1.0, n=2, tau_max=[1.0, 0.0])


def test_pd_gravity_regulates_to_zero_error_where_plain_pd_cannot(hand9):
    from limbsim.control import hold
    from limbsim.sim import simulate

    goal = np.radians([40, 30, 20] * 3)
    inertia = 1 / np.diag(np.linalg.inv(hand9.mass_matrix(goal)))  # each joint's effective inertia
    kp, kv = 30.0**2 * inertia, 2 * 30.0 * inertia  # ωn = 30 rad/s, ζ = 1 on a lone joint
    # the coupled hand has slow modes (≈ 5 s⁻¹ of damping) at these gains: let it settle for 6 s
    with_g = simulate(hand9, PDGravity(hand9, kp, kv), hold(goal, 6.0), 6.0, q0=hand9.q_zero, qd0=np.zeros(9))
    plain = simulate(hand9, PID(kp, kv, 0.0, n=9), hold(goal, 6.0), 6.0, q0=hand9.q_zero, qd0=np.zeros(9))
    assert np.abs(with_g.error[-1]).max() < 1e-5
    # plain PD settles where Kp e = g(q): its offset is the gravity torque over Kp
    np.testing.assert_allclose(plain.error[-1] * kp, hand9.gravity(plain.q[-1]), rtol=1e-3, atol=1e-9)
    assert np.abs(plain.error[-1]).max() > 1e-3


def test_hand9_setup_goal_is_table_2_1_exactly():
    from limbsim.control.presets import position_setup
    hand = limbsim.load("hand9")
    table_2_1 = dict(zip(hand.joint_names, np.radians([86, 74, 57] * 3)))    # the set-points the setup used to list
    assert np.array_equal(position_setup(hand).goal, [table_2_1[j] for j in hand.joint_names])

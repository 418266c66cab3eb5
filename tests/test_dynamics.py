"""Dynamic-model identities at random states, for every shipped robot."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import limbsim
from limbsim import PointForce
from conftest import random_state


def test_mass_matrix_symmetric_positive_definite(robot, rng):
    for _ in range(20):
        M = robot.mass_matrix(robot.random_configuration(rng))
        np.testing.assert_allclose(M, M.T, atol=1e-15)
        assert np.linalg.eigvalsh(M).min() > 0


def test_inverse_dynamics_at_rest_is_gravity(robot, rng):
    for _ in range(20):
        q = robot.random_configuration(rng)
        np.testing.assert_allclose(robot.inverse_dynamics(q, 0 * q, 0 * q), robot.gravity(q), atol=1e-12)


def test_forward_dynamics_inverts_inverse_dynamics(robot, rng):
    for _ in range(20):
        q, qd, a = random_state(robot, rng)
        tau = robot.inverse_dynamics(q, qd, a)
        np.testing.assert_allclose(robot.forward_dynamics(q, qd, tau), a, rtol=1e-7, atol=1e-7)


def test_inverse_dynamics_is_mass_matrix_times_acceleration_plus_nonlinear(robot, rng):
    for _ in range(20):
        q, qd, a = random_state(robot, rng)
        lhs = robot.inverse_dynamics(q, qd, a)
        rhs = robot.mass_matrix(q) @ a + robot.nonlinear_effects(q, qd)
        np.testing.assert_allclose(lhs, rhs, atol=1e-12 * max(1.0, np.abs(lhs).max()))


def test_coriolis_matrix_reproduces_velocity_terms_and_passivity(robot, rng):
    for _ in range(10):
        q, qd, _ = random_state(robot, rng)
        C = robot.coriolis_matrix(q, qd)
        velocity_terms = robot.nonlinear_effects(q, qd) - robot.gravity(q) - robot.friction_torque(qd)
        np.testing.assert_allclose(C @ qd, velocity_terms, atol=1e-12)
        # Ṁ − 2C is skew-symmetric; Ṁ by central differences along q̇
        h = 1e-6
        Mdot = (robot.mass_matrix(q + h * qd) - robot.mass_matrix(q - h * qd)) / (2 * h)
        S = Mdot - 2 * C
        np.testing.assert_allclose(S + S.T, 0, atol=1e-7 * max(1e-6, np.abs(Mdot).max()) + 1e-12)


def test_point_force_on_a_phalanx_maps_through_minus_point_jacobian_transpose(robot, rng):
    frame = [f.name for f in robot.description.joints][-2]  # a middle phalanx of the last finger
    point = np.array([0.008, 0.003, 0.001])
    for _ in range(10):
        q, qd, a = random_state(robot, rng)
        F = rng.normal(size=3)
        with_force = robot.inverse_dynamics(q, qd, a, [PointForce(frame, F, point)])
        expected = robot.inverse_dynamics(q, qd, a) - robot.point_jacobian(q, frame, point).T @ F
        np.testing.assert_allclose(with_force, expected, atol=1e-12)
        # and forward dynamics sees the same force
        acc = robot.forward_dynamics(q, qd, with_force, [PointForce(frame, F, point)])
        np.testing.assert_allclose(acc, a, rtol=1e-7, atol=1e-7)


def test_pure_moment_maps_through_angular_jacobian(hand9, rng):
    q, qd, a = random_state(hand9, rng)
    moment = np.array([0.01, -0.02, 0.005])
    tau = hand9.inverse_dynamics(q, qd, a, [PointForce("thumb_ip", np.zeros(3), moment=moment)])
    J = hand9.jacobian(q, "thumb_ip", "world_aligned")
    np.testing.assert_allclose(tau, hand9.inverse_dynamics(q, qd, a) - J[3:].T @ moment, atol=1e-12)


def test_rotor_inertia_is_on_the_mass_matrix_diagonal(hand9, rng):
    import dataclasses
    desc = hand9.description
    bare = limbsim.Robot(dataclasses.replace(
        desc, frames=tuple(dataclasses.replace(f, rotor_inertia=0.0) for f in desc.frames)))
    q = hand9.random_configuration(rng)
    np.testing.assert_allclose(hand9.mass_matrix(q) - bare.mass_matrix(q), np.diag(hand9.rotor_inertia), atol=1e-18)


def test_friction_enters_inverse_and_forward_dynamics(hand9, rng):
    import dataclasses
    desc = hand9.description
    rough = limbsim.Robot(dataclasses.replace(
        desc, frames=tuple(dataclasses.replace(f, viscous=0.01, coulomb=0.002) if f.is_joint else f
                           for f in desc.frames)))
    q, qd, a = random_state(rough, rng)
    diff = rough.inverse_dynamics(q, qd, a) - hand9.inverse_dynamics(q, qd, a)
    np.testing.assert_allclose(diff, 0.01 * qd + 0.002 * np.sign(qd), atol=1e-15)
    np.testing.assert_allclose(rough.forward_dynamics(q, qd, rough.inverse_dynamics(q, qd, a)), a, atol=1e-6)


def test_gravity_does_no_work_against_the_potential_energy(robot, rng):
    """g(q) = ∂U/∂q, with U = −Σ m_i gᵀ c_i computed body by body from Pinocchio's centres of mass."""
    import pinocchio as pin

    def potential(q):
        pin.forwardKinematics(robot.model, robot.data, q)
        U = 0.0
        for j in range(1, robot.model.njoints):
            I = robot.model.inertias[j]
            c = robot.data.oMi[j].act(I.lever)
            U -= I.mass * robot.model.gravity.linear @ c
        return U

    q = robot.random_configuration(rng)
    h = 1e-6
    grad = np.array([(potential(q + h * e) - potential(q - h * e)) / (2 * h) for e in np.eye(robot.n)])
    np.testing.assert_allclose(robot.gravity(q), grad, atol=1e-8)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_identities_property(hand9, seed):
    rng = np.random.default_rng(seed)
    q, qd, a = random_state(hand9, rng)
    tau = hand9.inverse_dynamics(q, qd, a)
    np.testing.assert_allclose(hand9.forward_dynamics(q, qd, tau), a, rtol=1e-7, atol=1e-7)


def test_bad_external_force_is_named(hand9):
    q = hand9.q_zero
    with pytest.raises(ValueError, match=r"f_ext\[0\]\.force"):
        hand9.inverse_dynamics(q, q, q, [PointForce("middle_dip", [1.0, 2.0])])
    with pytest.raises(ValueError, match=r"f_ext\[0\] must be a PointForce"):
        hand9.inverse_dynamics(q, q, q, [("middle_dip", [1, 2, 3])])

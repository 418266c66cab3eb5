"""Batch dynamics (`Robot.inverse_dynamics_batch`, `forward_dynamics_batch`) against the per-call methods.

Reference: the per-call `inverse_dynamics` / `forward_dynamics` (Pinocchio's `rnea` / `aba` one state
at a time), which the batch methods must equal to 1e-12 (issue #15). An identity between two paths
over the same model: it checks the batching (layout, friction, the pool), not the model's numbers.
The robots cover friction (the Panda fixture and a friction-scaled arm15), rotor inertia (arm15) and
full inertia tensors (the Panda).
"""

import dataclasses

import numpy as np
import pytest

import limbsim


def _with_friction(robot):
    frames = tuple(dataclasses.replace(f, viscous=0.3, coulomb=0.05) for f in robot.description.frames)
    return limbsim.Robot(dataclasses.replace(robot.description, frames=frames))


@pytest.fixture(scope="module", params=["hand9", "arm15_friction", "panda"])
def batch_robot(request, panda):
    if request.param == "panda":
        return panda
    if request.param == "arm15_friction":
        return _with_friction(limbsim.load("arm15"))
    return limbsim.load(request.param)


def test_batch_equals_per_call(batch_robot):
    rng = np.random.default_rng(15)
    N, n = 200, batch_robot.n
    Q = np.array([batch_robot.random_configuration(rng) for _ in range(N)])
    V, A = rng.uniform(-2, 2, (2, N, n))
    tau = batch_robot.inverse_dynamics_batch(Q, V, A)
    expected = np.array([batch_robot.inverse_dynamics(q, v, a) for q, v, a in zip(Q, V, A)])
    assert tau.shape == (N, n)
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12 * max(1.0, np.abs(expected).max()))
    # The torques of the accelerations A (random torques drive arm15's 1e-9 kg·m² phalanges to 1e7 rad/s²).
    T = expected
    qdd = batch_robot.forward_dynamics_batch(Q, V, T, threads=2)
    expected = np.array([batch_robot.forward_dynamics(q, v, t) for q, v, t in zip(Q, V, T)])
    # Both run ABA in the same convention (rigid_body.ABA_CONVENTION), so they agree to rounding of the
    # layout only; the scale is the largest q̈ (random torques drive arm15's phalanges to 1e7 rad/s²).
    np.testing.assert_allclose(qdd, expected, rtol=0, atol=1e-12 * max(1.0, np.abs(expected).max()))


def test_batch_shapes_are_named(hand9):
    with pytest.raises(ValueError, match="V must have shape"):
        hand9.inverse_dynamics_batch(np.zeros((3, 9)), np.zeros((2, 9)), np.zeros((3, 9)))
    with pytest.raises(ValueError, match=r"Q must have shape \(N, 9\)"):
        hand9.forward_dynamics_batch(np.zeros(9), np.zeros(9), np.zeros(9))

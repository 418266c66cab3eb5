"""MuJoCo against Pinocchio without contact: the same model, two independent engines (issue 6).

The MJCF export is checked against the Pinocchio model it is derived from by
quantities MuJoCo computes itself: body poses (its own kinematics), inverse
dynamics (``mj_inverse``, its own recursive algorithm) and trajectories under
the same controller (its RK4 against SciPy's DOP853 on ``Robot.forward_dynamics``).
"""

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import solve_ivp

import limbsim
from limbsim.control.pd_gravity import PDGravity
from limbsim.control.trajectory import rest_to_rest
from limbsim.models.mjcf import ContactSettings, Mount, SceneObject, build_mujoco_model, fingertips, robot_mjcf
from limbsim.sim.mujoco_sim import CoSimulation, MujocoPlant, consistency_model


def test_body_poses_match_pinocchio_frames(robot, rng):
    plant = MujocoPlant(robot, consistency_model(robot))
    for _ in range(5):
        q = robot.random_configuration(rng)
        plant.set_state(q)
        for name in robot.joint_names:
            T = robot.frame_pose(q, name)
            body = plant.model.body(name).id
            np.testing.assert_allclose(plant.data.xpos[body], T[:3, 3], atol=1e-12)
            np.testing.assert_allclose(plant.data.xmat[body].reshape(3, 3), T[:3, :3], atol=1e-12)


def test_total_mass_and_fingertip_sensors(robot):
    model = consistency_model(robot)
    total = sum(f.mass for f in robot.description.frames)
    assert model.body_subtreemass[0] == pytest.approx(total, rel=1e-12)
    tips = fingertips(robot)
    assert [model.sensor(i).name for i in range(model.nsensor)] == [f"touch_{t}" for t in tips]


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), name=st.sampled_from(["hand9", "arm15"]))
def test_mj_inverse_matches_rnea(seed, name):
    robot = limbsim.load(name)
    plant = MujocoPlant(robot, consistency_model(robot))
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng)
    qd, qdd = rng.uniform(-3, 3, robot.n), rng.uniform(-10, 10, robot.n)
    # Coulomb friction is a constraint in MuJoCo (frictionloss), disabled here; RNEA's model adds it.
    expected = robot.inverse_dynamics(q, qd, qdd) - robot.coulomb * np.sign(qd)
    got = plant.inverse_dynamics(q, qd, qdd)
    assert np.max(np.abs(got - expected)) <= 1e-8 * np.max(np.abs(expected))


def _pinocchio_zoh_run(robot, controller, reference, q0, period, steps):
    """The Pinocchio plant under the same zero-order-hold controller, each interval solved tightly."""
    x = np.r_[q0, np.zeros(robot.n)]
    out = [q0.copy()]
    controller.reset()
    for k in range(steps):
        t = k * period
        tau = controller.torque(t, x[:robot.n], x[robot.n:], reference(t))
        sol = solve_ivp(lambda _t, s: np.r_[s[robot.n:], robot.forward_dynamics(s[:robot.n], s[robot.n:], tau)],
                        (t, t + period), x, method="DOP853", rtol=1e-12, atol=1e-12)
        x = sol.y[:, -1]
        out.append(x[:robot.n].copy())
    return np.array(out)


def test_trajectories_agree_without_contact(robot):
    period, duration = 1e-3, 1.0
    plant = MujocoPlant(robot, consistency_model(robot, timestep=period, integrator="RK4"))
    q0 = 0.5 * (robot.q_min + robot.q_max)
    q1 = q0 + 0.2 * (robot.q_max - robot.q_min)
    reference = rest_to_rest(q0, q1, duration=0.8).evaluate
    omega = 30.0
    inertia = np.diag(robot.mass_matrix(q0))

    def controller():
        return PDGravity(robot.copy(), kp=inertia * omega**2, kv=2 * omega * inertia)

    plant.set_state(q0)
    mj = CoSimulation(plant, controller(), reference, period).run(duration)
    pin_q = _pinocchio_zoh_run(robot, controller(), reference, q0, period, len(mj.t) - 1)
    assert np.ptp(mj.q, axis=0).max() > 0.1  # the robot really moved
    assert np.max(np.abs(mj.q - pin_q)) < 1e-6


def test_export_rejects_bad_input(hand9):
    with pytest.raises(ValueError, match="min_radius"):
        robot_mjcf(hand9, min_radius=0.05, max_radius=0.01)
    with pytest.raises(ValueError, match="objects"):
        robot_mjcf(hand9, objects=[SceneObject("middle_mcp", "sphere", (0.01,), mass=0.1)])
    with pytest.raises(ValueError, match="size"):
        SceneObject("ball", "sphere", (0.01, 0.02))
    with pytest.raises(ValueError, match="slides"):
        Mount(slides=("w",))
    with pytest.raises(ValueError, match="impratio"):
        ContactSettings(impratio=0.5)


def test_free_object_falls_freely(hand9):
    """A free sphere away from the robot falls as ½ g t² (MuJoCo's free joint, the export's gravity)."""
    ball = SceneObject("ball", "sphere", (0.01,), pos=(1.0, 0.0, 1.0), mass=0.05)
    model = build_mujoco_model(hand9, [ball], settings=ContactSettings(timestep=1e-3, integrator="RK4"))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=500)
    assert data.body("ball").xpos[2] == pytest.approx(1.0 - 0.5 * 9.81 * 0.5**2, abs=1e-9)

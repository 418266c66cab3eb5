"""MuJoCo against Pinocchio without contact: the same model, two independent engines (issue 6).

The MJCF export is checked against the Pinocchio model it is derived from by
quantities MuJoCo computes itself: body poses (its own kinematics), inverse
dynamics (``mj_inverse``, its own recursive algorithm) and trajectories under
the same controller (its RK4 against SciPy's DOP853 in ``limbsim.sim.simulate``).
"""

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import limbsim
from limbsim.control.pd_gravity import PDGravity
from limbsim.control.trajectory import rest_to_rest
from limbsim.models.mjcf import ContactSettings, Mount, SceneObject, build_mujoco_model, fingertips, robot_mjcf
from limbsim.sim.mujoco_sim import (CoSimulation, MujocoPlant, consistency_model, inverse_dynamics_agreement,
                                    trajectory_agreement)
from limbsim.sim.simulator import simulate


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
    assert [model.sensor(i).name for i in range(model.nsensor)] == [f"{kind}_{t}" for t in tips
                                                                    for kind in ("touch", "force")]


def test_fingertip_force_sensor_carries_the_distal_weight(hand9, rng):
    """At rest under gravity compensation, each distal phalanx is held up by exactly its weight."""
    plant = MujocoPlant(hand9, consistency_model(hand9))
    q = hand9.random_configuration(rng)
    plant.set_state(q)
    plant.apply_torque(hand9.gravity(q))
    mujoco.mj_forward(plant.model, plant.data)
    masses = np.array([plant.model.body_mass[plant.model.site_bodyid[plant.model.site(t).id]] for t in plant.tips])
    forces = plant.tip_forces()
    np.testing.assert_allclose(np.abs(forces[:, 2]), masses * 9.81, rtol=1e-9)
    np.testing.assert_allclose(forces[:, :2], 0.0, atol=1e-12)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), name=st.sampled_from(["hand9", "arm15"]))
def test_mj_inverse_matches_rnea(seed, name):
    assert inverse_dynamics_agreement(limbsim.load(name), samples=3, seed=seed) <= 1e-8


def test_trajectories_agree_without_contact(robot):
    difference, excursion = trajectory_agreement(robot, duration=1.0, period=1e-3)
    assert excursion > 0.1  # the robot really moved
    assert difference < 1e-6


def test_mismatched_models_do_not_agree(hand9):
    """The comparison can fail: a plant whose phalanx is 1 % heavier drifts away from the model."""
    import dataclasses

    frames = list(hand9.description.frames)
    frames[2] = dataclasses.replace(frames[2], mass=1.01 * frames[2].mass)
    heavier = limbsim.Robot(dataclasses.replace(hand9.description, frames=tuple(frames)))
    plant = MujocoPlant(heavier, consistency_model(heavier))
    q0 = 0.5 * (hand9.q_min + hand9.q_max)
    plant.set_state(q0)
    trajectory = rest_to_rest(q0, q0 + 0.2, duration=0.4)
    gains = dict(kp=np.diag(hand9.mass_matrix(q0)) * 900, kv=np.diag(hand9.mass_matrix(q0)) * 60)
    mj = CoSimulation(plant, PDGravity(hand9.copy(), **gains), trajectory.evaluate, 1e-3).run(0.5)
    pin_q = simulate(hand9, PDGravity(hand9.copy(), **gains), trajectory, 0.5, integrator="DOP853", control_rate=1e3,
                     rtol=1e-12, atol=1e-12, q0=q0, qd0=np.zeros(hand9.n), limit_to_ranges=False).q
    assert np.max(np.abs(mj.q - pin_q)) > 1e-5


def test_export_rejects_bad_input(hand9):
    with pytest.raises(ValueError, match="min_radius"):
        robot_mjcf(hand9, min_radius=0.05, max_radius=0.01)
    with pytest.raises(ValueError, match="objects"):
        robot_mjcf(hand9, objects=[SceneObject("middle_mcp", "sphere", (0.01,), mass=0.1)])
    with pytest.raises(ValueError, match="size"):
        SceneObject("ball", "sphere", (0.01, 0.02))
    with pytest.raises(ValueError, match="size of a sphere"):
        SceneObject("ball", "sphere", 0.01)
    with pytest.raises(ValueError, match="size of a box"):
        SceneObject("ball", "box", (0.01, float("nan"), 0.01))
    with pytest.raises(ValueError, match=r"pos must have shape \(3,\)"):
        SceneObject("ball", "sphere", (0.01,), pos=1.0)
    with pytest.raises(ValueError, match="euler"):
        SceneObject("ball", "sphere", (0.01,), euler=(0.0, 1.0))
    with pytest.raises(ValueError, match="translation"):
        Mount(translation=0.0)
    with pytest.raises(ValueError, match=r"rotation must have shape \(3, 3\)"):
        Mount(rotation=np.eye(2))
    assert len({SceneObject("ball", "sphere", (0.01,)), SceneObject("ball", "sphere", (0.01,))}) == 1
    with pytest.raises(ValueError, match="slides"):
        Mount(slides=("w",))
    with pytest.raises(ValueError, match="impratio"):
        ContactSettings(impratio=0.5)


def test_plant_and_cosimulation_reject_bad_input(hand9):
    plant = MujocoPlant(hand9, consistency_model(hand9))
    with pytest.raises(ValueError, match=r"q must have shape \(9,\)"):
        plant.set_state(np.zeros(3))
    with pytest.raises(ValueError, match=r"qd must have shape \(9,\)"):
        plant.set_state(hand9.q_zero, np.zeros(8))
    with pytest.raises(ValueError, match=r"tau must have shape \(9,\)"):
        plant.apply_torque([1.0, 2.0])
    with pytest.raises(ValueError, match="qdd"):
        plant.inverse_dynamics(hand9.q_zero, hand9.q_zero, np.full(9, np.nan))
    from limbsim.control.trajectory import hold

    controller, reference = PDGravity(hand9, kp=0.01, kv=1e-4), hold(hand9.q_zero, 1.0).evaluate
    with pytest.raises(ValueError, match="control_period must be finite"):
        CoSimulation(plant, controller, reference, float("inf"))
    with pytest.raises(ValueError, match="duration must be finite"):
        CoSimulation(plant, controller, reference, 1e-3).run(float("inf"))


def test_free_object_falls_freely(hand9):
    """A free sphere away from the robot falls as ½ g t² (MuJoCo's free joint, the export's gravity)."""
    ball = SceneObject("ball", "sphere", (0.01,), pos=(1.0, 0.0, 1.0), mass=0.05)
    model = build_mujoco_model(hand9, [ball], settings=ContactSettings(timestep=1e-3, integrator="RK4"))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=500)
    assert data.body("ball").xpos[2] == pytest.approx(1.0 - 0.5 * 9.81 * 0.5**2, abs=1e-9)

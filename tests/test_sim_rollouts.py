"""`limbsim.sim.rollouts` (mujoco.rollout) against a Python loop of `mj_step`.

Reference: MuJoCo's own `mj_step` called once per step from the same initial state with the same
controls (the per-call path); the batch must reproduce its states to 1e-12.
"""

import mujoco
import numpy as np

import limbsim
from limbsim.models.mjcf import robot_mjcf
from limbsim.sim.rollouts import initial_states, rollouts


def test_rollouts_equal_a_loop_of_mj_step():
    hand = limbsim.load("hand9")
    model = mujoco.MjModel.from_xml_string(robot_mjcf(hand))
    rng = np.random.default_rng(3)
    N, nstep = 6, 40
    qpos = rng.uniform(hand.q_min, hand.q_max, (N, hand.n))
    states = initial_states(model, qpos, rng.uniform(-1, 1, (N, model.nv)))
    controls = rng.uniform(-1e-3, 1e-3, (N, nstep, model.nu))
    batch = rollouts(model, states, controls, nstep, threads=2)
    data = mujoco.MjData(model)
    loop = np.empty_like(batch)
    for k in range(N):
        mujoco.mj_setState(model, data, states[k], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for s in range(nstep):
            data.ctrl[:] = controls[k, s]
            mujoco.mj_step(model, data)
            mujoco.mj_getState(model, data, loop[k, s], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    assert np.abs(batch - loop).max() <= 1e-12

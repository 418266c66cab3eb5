"""Many short open-loop MuJoCo rollouts of one model at once (``mujoco.rollout``).

A study that asks how a hand responds from many initial states (a Monte Carlo over
postures and speeds, a sweep of constant torques) runs many short rollouts of one
model. ``mujoco.rollout.rollout`` steps them in C++ (one ``MjData`` per thread)
instead of one Python call of ``mj_step`` per step; the states it returns are the
ones ``mj_step`` gives (the same physics; tests/test_sim_rollouts.py).
"""

from __future__ import annotations

import mujoco
import numpy as np
from mujoco import rollout as _rollout

__all__ = ["initial_states", "rollouts"]

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


def initial_states(model: mujoco.MjModel, qpos, qvel) -> np.ndarray:
    """Full physics states (the layout ``rollout`` takes) of the model at rows of qpos, qvel.

    Parameters
    ----------
    model : mujoco.MjModel
    qpos : (N, nq) array_like
    qvel : (N, nv) array_like

    Returns
    -------
    (N, nstate) ndarray
    """
    qpos, qvel = np.atleast_2d(qpos), np.atleast_2d(qvel)
    if qpos.shape[1:] != (model.nq,) or qvel.shape != (qpos.shape[0], model.nv):
        raise ValueError(f"qpos must be (N, {model.nq}) and qvel (N, {model.nv}), got {qpos.shape}, {qvel.shape}")
    data = mujoco.MjData(model)
    out = np.empty((qpos.shape[0], mujoco.mj_stateSize(model, _FULL)))
    for k, (q, v) in enumerate(zip(qpos, qvel)):
        mujoco.mj_resetData(model, data)
        data.qpos[:], data.qvel[:] = q, v
        mujoco.mj_getState(model, data, out[k], _FULL)
    return out


def rollouts(model: mujoco.MjModel, states, controls, nstep: int, threads: int = 1) -> np.ndarray:
    """Roll the model out from each initial state under its open-loop controls.

    Parameters
    ----------
    model : mujoco.MjModel
    states : (N, nstate) array_like
        Full physics states (:func:`initial_states`).
    controls : (N, nstep, nu) or (N, nu) array_like
        Actuator controls per step, or held constant.
    nstep : int
        Steps of ``model.opt.timestep`` per rollout.
    threads : int
        MuJoCo threads (1 inside a study worker, whose processes already use the cores).

    Returns
    -------
    (N, nstep, nstate) ndarray
        The state after each step.

    Examples
    --------
    >>> import mujoco, numpy as np
    >>> m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><joint name="j" type="hinge"/>'
    ...     '<geom size="0.1" pos="0 0 -0.5"/></body></worldbody><actuator><motor joint="j"/></actuator></mujoco>')
    >>> x = rollouts(m, initial_states(m, [[0.1], [0.2]], [[0.0], [0.0]]), np.zeros((2, 1)), nstep=10)
    >>> x.shape
    (2, 10, 3)
    """
    if not (isinstance(nstep, int) and nstep >= 1):
        raise ValueError(f"nstep must be an integer >= 1, got {nstep!r}")
    states = np.atleast_2d(np.asarray(states, dtype=float))
    controls = np.asarray(controls, dtype=float)
    if controls.ndim == 2:
        controls = np.repeat(controls[:, None, :], nstep, axis=1)
    if controls.shape != (states.shape[0], nstep, model.nu):
        raise ValueError(f"controls must be (N, nstep, {model.nu}) or (N, {model.nu}), got {controls.shape}")
    datas = [mujoco.MjData(model) for _ in range(threads)]
    state, _ = _rollout.rollout(model, datas if threads > 1 else datas[0], states, controls, nstep=nstep)
    return state

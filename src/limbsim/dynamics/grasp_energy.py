"""Battery energy of a grasp cycle from the drives' electrical model: approach, hold, release.

A cycle is three phases (seed 002 §2.7's motors driven through their drive trains,
:mod:`limbsim.dynamics.drive`):

1. **approach**: a rest-to-rest quintic from the open posture to the grip posture;
2. **hold** for T seconds at the grip posture against gravity and the grip torque
   τ_grip (the joint torques that press the object, e.g. Jᵀ f at the fingertips);
3. **release**: the quintic back to the open posture, the object let go.

Each joint's electrical power is V i with V = R i + L di/dt + K_b N q̇ and i from the motor
torque the joint torque needs (:func:`~limbsim.dynamics.drive.motor_demand`). The battery pays
max(V i, 0): a motor that generates (a load driving it back) is taken to return nothing, as with
a plain H-bridge without regeneration. While holding, q̇ = 0 and a gear holds with the least
motor torque its static friction allows, η_b τ / N: R (η_b τ / (N K_t))² per joint for a
back-drivable gear, nothing for a self-locking one (η_b ≤ 0) — the reason a prosthesis
with a worm or lead screw holds a grip with the motor off. (The least holding current is the
best a holding controller can do with a back-drivable gear, so the advantage of the self-locking
gear is, if anything, understated.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control.trajectory import rest_to_rest
from .drive import motor_demand, time_integral
from .sizing import _seconds, sampled_torques

__all__ = ["GraspEnergy", "grasp_cycle_energy"]


@dataclass(frozen=True)
class GraspEnergy:
    """Energy drawn from the battery in one grasp cycle [J], per phase, and the power trace.

    Attributes
    ----------
    approach, hold, release : float
        Σ over joints of ∫ max(V i, 0) dt over each phase [J].
    t : (m,) ndarray
        Times of the trace [s] (approach, hold, release back to back).
    power : (m,) ndarray
        Σ over joints of max(V i, 0) [W].
    hold_power : float
        The holding phase's constant power [W].
    """

    approach: float
    hold: float
    release: float
    t: np.ndarray
    power: np.ndarray
    hold_power: float

    @property
    def total(self) -> float:
        """approach + hold + release [J]."""
        return self.approach + self.hold + self.release


def _phase(robot, drives, q_from, q_to, move_time, samples):
    t, ref, tau = sampled_torques(robot, rest_to_rest(q_from, q_to, move_time), move_time, samples)
    p = np.maximum(motor_demand(drives, tau, ref.qd, t).power, 0.0).sum(axis=1)
    return t, p


def grasp_cycle_energy(robot, q_open, q_grip, move_time: float, hold_time: float, hold_torque=None,
                       samples: int = 401) -> GraspEnergy:
    """Energy of approach, hold and release through the robot's drives.

    Parameters
    ----------
    robot : Robot
        Every actuated joint must have a ``drive`` (its reflected inertia is in the robot).
    q_open, q_grip : (n,) array_like
        Open and grip postures [rad or m].
    move_time : float
        Duration of the approach and of the release [s] > 0.
    hold_time : float
        T [s] ≥ 0.
    hold_torque : (n,) array_like, optional
        Grip torques τ_grip added to gravity while holding [N·m or N]; default zero.
    samples : int
        Samples per motion phase (≥ 3), trapezoidal integration.

    Returns
    -------
    GraspEnergy

    Raises
    ------
    ValueError
        Naming a joint without a drive, or a bad time or sample count.

    Examples
    --------
    >>> import limbsim
    >>> hand = limbsim.load("hand9")
    >>> e = grasp_cycle_energy(hand, hand.q_zero, hand.q_zero + 0.5, 0.5, 2.0, samples=51)
    >>> e.total > e.approach > 0, round(e.hold / e.hold_power, 9)
    (True, 2.0)
    """
    drives = [robot.description.frame(name).drive for name in robot.joint_names]
    missing = [name for name, d in zip(robot.joint_names, drives) if d is None]
    if missing:
        raise ValueError(f"robot {robot.name!r}: joints without a 'drive' have no electrical model: {missing}")
    move_time = _seconds(move_time, "move_time")
    if not (np.isfinite(hold_time) and hold_time >= 0):
        raise ValueError(f"hold_time must be >= 0 and finite [s], got {hold_time!r}")
    if int(samples) < 3:
        raise ValueError(f"samples must be >= 3, got {samples}")
    q_open, q_grip = np.asarray(q_open, float), np.asarray(q_grip, float)
    grip = np.zeros(robot.n) if hold_torque is None else np.asarray(hold_torque, float)
    t1, p1 = _phase(robot, drives, q_open, q_grip, move_time, int(samples))
    hold_tau = robot.gravity(q_grip) + grip
    hold_p = float(np.maximum(motor_demand(drives, hold_tau[None, :], np.zeros((1, robot.n)),
                                           at_rest="least").power, 0.0).sum())
    t3, p3 = _phase(robot, drives, q_grip, q_open, move_time, int(samples))
    t = np.concatenate([t1, [move_time, move_time + hold_time], t3 + move_time + hold_time])
    power = np.concatenate([p1, [hold_p, hold_p], p3])
    return GraspEnergy(time_integral(p1, t1), hold_p * hold_time, time_integral(p3, t3), t, power,
                       hold_p)

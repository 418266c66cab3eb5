"""Actuator sizing along a trajectory (seed 002 §2.7, Tables 2.15–2.16).

The thesis sizes each motor by ``Γ = I·α``: the inertia I of the chain the
joint carries, about the motor axis (Table 2.15, from CAD), times an assumed
angular acceleration α (Table 2.16). :func:`size_actuators` does the full
version: it runs a trajectory through the inverse dynamics (gravity, coupling,
Coriolis, friction and rotor inertia included) and reports per joint the peak
and RMS torque, the peak speed and mechanical power, the rotor inertia, and the
thesis's I·α estimate with I = ``A_jj(q) − Ia_j`` (the inertia of everything
beyond joint j about its axis: the diagonal of the mass matrix, maximised along
the path) and α the trajectory's peak acceleration; then picks the smallest
catalogue motor that covers the peak and RMS torques.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.trajectory import Trajectory
from ..robot import Robot
from .motors import THESIS_CATALOGUE, Motor, smallest_motor

__all__ = ["JointSizing", "size_actuators"]

@dataclass(frozen=True)
class JointSizing:
    """Sizing figures of one joint along a trajectory (SI units).

    Attributes
    ----------
    joint : str
    peak_torque, rms_torque : float
        max |τ| and √mean τ² [N·m].
    peak_speed : float
        max |q̇| [rad/s].
    peak_power : float
        max |τ q̇| [W].
    peak_acceleration : float
        max |q̈| [rad/s²].
    rotor_inertia : float
        Ia reflected to the joint [kg·m²].
    carried_inertia : float
        max over the path of A_jj(q) − Ia: the thesis's I (Table 2.15) [kg·m²].
    i_alpha : float
        ``carried_inertia · peak_acceleration``: the thesis's torque estimate [N·m].
    motor : Motor or None
        The smallest catalogue motor covering peak and RMS torque.
    """

    joint: str
    peak_torque: float
    rms_torque: float
    peak_speed: float
    peak_power: float
    peak_acceleration: float
    rotor_inertia: float
    carried_inertia: float
    i_alpha: float
    motor: Motor | None


def _seconds(value, name: str) -> float:
    """`value` as a positive finite float, or a ValueError naming `name`."""
    # float() alone would turn the string "1" into 1.0; np.isfinite("1") raises a TypeError.
    try:
        seconds = float(value) if not isinstance(value, (str, bytes)) else math.nan
    except (TypeError, ValueError):
        seconds = math.nan
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"{name} must be positive and finite [s], got {value!r}")
    return seconds


def sampled_torques(robot: Robot, trajectory: Trajectory, duration: float, samples: int):
    """(t, reference, τ): `samples` uniform times over [0, duration], the trajectory there and its inverse
    dynamics (m, n); ValueError naming a wrong joint count, `duration` or `samples`."""
    if trajectory.n != robot.n:
        raise ValueError(f"trajectory has {trajectory.n} joints, robot {robot.name!r} has {robot.n}")
    duration = _seconds(duration, "duration")
    if int(samples) < 2:
        raise ValueError(f"samples must be >= 2, got {samples}")
    t = np.linspace(0.0, duration, int(samples))
    ref = trajectory.evaluate(t)
    return t, ref, robot.inverse_dynamics_batch(ref.q, ref.qd, ref.qdd)   # the per-sample RNEA, in one C++ loop


def size_actuators(robot: Robot, trajectory: Trajectory, duration: float, samples: int = 1001,
                   catalogue=THESIS_CATALOGUE) -> list[JointSizing]:
    """Torque, speed and power per joint along `trajectory`, and a motor for each.

    Parameters
    ----------
    robot : Robot
    trajectory : Trajectory
        Evaluated on `samples` times uniformly over ``[0, duration]``.
    duration : float
        [s] > 0.
    samples : int
        ≥ 2.
    catalogue : sequence of Motor
        Default seed 002 Table 2.16.

    Returns
    -------
    list of JointSizing
        One per joint, in joint order.

    Raises
    ------
    ValueError
        When the trajectory's joint count differs from the robot's, or `duration` is not
        a positive finite number, or `samples` < 2.

    Examples
    --------
    >>> import limbsim
    >>> from limbsim.control import rest_to_rest
    >>> hand = limbsim.load("hand9")
    >>> rows = size_actuators(hand, rest_to_rest(hand.q_zero, hand.q_zero + 1.0, 1.0), 1.0, samples=101)
    >>> rows[0].joint, rows[0].peak_torque > rows[0].i_alpha > 0
    ('middle_mcp', True)
    """
    t, ref, tau = sampled_torques(robot, trajectory, duration, samples)
    diag = np.array([np.diag(robot.mass_matrix(q)) for q in ref.q])
    carried = diag.max(axis=0) - robot.rotor_inertia
    peak_acc = np.abs(ref.qdd).max(axis=0)
    peak = np.abs(tau).max(axis=0)
    rms = np.sqrt(np.mean(tau**2, axis=0))
    rows = []
    for j, joint in enumerate(robot.joint_names):
        rows.append(JointSizing(
            joint=joint, peak_torque=float(peak[j]), rms_torque=float(rms[j]),
            peak_speed=float(np.abs(ref.qd[:, j]).max()), peak_power=float(np.abs(tau[:, j] * ref.qd[:, j]).max()),
            peak_acceleration=float(peak_acc[j]), rotor_inertia=float(robot.rotor_inertia[j]),
            carried_inertia=float(carried[j]), i_alpha=float(carried[j] * peak_acc[j]),
            motor=smallest_motor(peak[j], rms[j], catalogue)))
    return rows

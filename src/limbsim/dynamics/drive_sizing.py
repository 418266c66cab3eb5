"""Drive-train sizing along a trajectory: currents, voltages, power, heat, and a motor + gear per joint.

:func:`size_drives` runs a trajectory through the inverse dynamics (as
:func:`~limbsim.dynamics.sizing.size_actuators` does) and, for each joint, through its drive
(:func:`~limbsim.dynamics.drive.motor_demand`): the motor current and voltage (R i + L di/dt +
K_b N q̇), the electrical power, the RMS current against the continuous (thermal) rating and
the motor speed against its top speed. It checks the drive the description gives (for the shipped
robots, the thesis's choice) against every limit, and picks from a catalogue the motor + gear that
meets all of them: the smallest motor (by D²L) and, for that motor, the lowest ratio.

The reflected inertia N² J changes with the gear, so each candidate is evaluated with its own
rotor inertia at the joint: τ = τ_robot + (N² J − Ia_robot) q̈, with τ_robot the robot's inverse
dynamics (which carries the description's Ia).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..control.trajectory import Trajectory
from ..models.drive_train import DriveTrain
from .drive import motor_demand, time_integral
from .motors import DRIVE_CATALOGUE, GEARS
from .sizing import sampled_torques

__all__ = ["DriveCheck", "DriveSizing", "check_drive", "size_drives"]

@dataclass(frozen=True)
class DriveCheck:
    """One drive along one joint's motion (SI units).

    Attributes
    ----------
    drive : DriveTrain
    peak_current, rms_current : float
        max |i|, √mean i² [A].
    peak_voltage : float
        max |V| [V].
    peak_power, mean_power : float
        max V i and the mean of max(V i, 0) (drawn from the supply) [W].
    peak_motor_speed : float
        max |N q̇| [rad/s].
    thermal : float
        rms_current / continuous_current (≤ 1 meets the rating).
    violations : tuple of str
        The limits not met ("voltage", "current", "thermal", "speed"), each with the numbers.
    """

    drive: DriveTrain
    peak_current: float
    rms_current: float
    peak_voltage: float
    peak_power: float
    mean_power: float
    peak_motor_speed: float
    thermal: float
    violations: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        """True when every limit is met."""
        return not self.violations

    @property
    def back_drivable(self) -> bool:
        return self.drive.back_drivable


@dataclass(frozen=True)
class DriveSizing:
    """Drive figures of one joint: the description's drive (if any) and the catalogue's pick."""

    joint: str
    given: DriveCheck | None
    chosen: DriveCheck | None


def check_drive(drive: DriveTrain, tau, qd, t, holding=None) -> DriveCheck:
    """Check one drive against its limits for joint torques `tau` and speeds `qd` at times `t`.

    Parameters
    ----------
    drive : DriveTrain
    tau, qd, t : (m,) array_like
        Joint torque [N·m or N] (the drive's reflected inertia included), speed and time [s].
    holding : (m,) bool array_like, optional
        Samples of a hold, where the gear's static friction helps (``motor_demand``'s ``at_rest="least"``);
        elsewhere a joint at rest needs the motoring current.

    Returns
    -------
    DriveCheck

    Examples
    --------
    A 0.5 N·m hold through 100:1 (K_t = 0.01 N·m/A, R = 2 Ω, 6 V, 1 A peak, 0.2 A continuous):
    0.5 A, above the peak and thermal ratings.

    >>> d = DriveTrain(torque_constant=0.01, resistance=2.0, ratio=100.0, voltage_limit=6.0,
    ...                current_limit=1.0, continuous_current=0.2)
    >>> c = check_drive(d, [0.5, 0.5], [0.0, 0.0], [0.0, 1.0])
    >>> c.peak_current, c.thermal, [v.split(":")[0] for v in c.violations]
    (0.5, 2.5, ['thermal'])
    """
    tau, qd, t = (np.asarray(x, float).reshape(-1, 1) for x in (tau, qd, t))
    hold = np.zeros(len(t), bool) if holding is None else np.asarray(holding, bool)
    i, v, p, speed_m = (np.empty(len(t)) for _ in range(4))
    # The motion with L di/dt; the hold (constant current) apart, so the step between them is no spike.
    for mask, times, rest in ((~hold, t[~hold, 0], "motoring"), (hold, None, "least")):
        if mask.any():
            d = motor_demand([drive], tau[mask], qd[mask], times, at_rest=rest)
            i[mask], v[mask], p[mask], speed_m[mask] = d.current[:, 0], d.voltage[:, 0], d.power[:, 0], d.motor_speed[:, 0]
    span = float(t[-1, 0] - t[0, 0])
    peak_i, rms_i = float(np.abs(i).max()), math.sqrt(_time_mean(i**2, t[:, 0]) if span > 0 else float(np.mean(i**2)))
    peak_v, speed = float(np.abs(v).max()), float(np.abs(speed_m).max())
    thermal = rms_i / drive.continuous_current if math.isfinite(drive.continuous_current) else 0.0
    violations = []
    if peak_v > drive.voltage_limit:
        violations.append(f"voltage: peak {peak_v:.3g} V > {drive.voltage_limit:.3g} V")
    if peak_i > drive.current_limit:
        violations.append(f"current: peak {peak_i:.3g} A > {drive.current_limit:.3g} A")
    if thermal > 1.0:
        violations.append(f"thermal: RMS {rms_i:.3g} A > {drive.continuous_current:.3g} A continuous")
    if speed > drive.speed_limit:
        violations.append(f"speed: motor {speed:.3g} rad/s > {drive.speed_limit:.3g} rad/s")
    mean_p = _time_mean(np.maximum(p, 0.0), t[:, 0]) if span > 0 else float(np.maximum(p, 0.0).mean())
    return DriveCheck(drive, peak_i, rms_i, peak_v, float(p.max()), mean_p, speed, thermal, tuple(violations))


def _time_mean(x: np.ndarray, t: np.ndarray) -> float:
    """Time average of samples `x` at (non-uniform) times `t`."""
    return time_integral(x, t) / float(t[-1] - t[0])


def size_drives(robot, trajectory: Trajectory, duration: float, samples: int = 1001,
                motors=DRIVE_CATALOGUE, gears=GEARS, hold_torque=None, hold_time: float = 0.0) -> list[DriveSizing]:
    """Per joint: the description's drive checked, and the smallest catalogue motor + gear meeting all limits.

    Parameters
    ----------
    robot : Robot
    trajectory : Trajectory
        Evaluated on `samples` times over ``[0, duration]``.
    duration : float
        [s] > 0.
    samples : int
        ≥ 2.
    motors : sequence of Motor
        Those without electrical data (``Motor.electrical`` False) are skipped.
    gears : sequence of Gear
    hold_torque : (n,) array_like, optional
        After the motion, a hold of `hold_time` seconds at its end posture against gravity plus this
        torque (a grip) [N·m or N], where the gear's static friction helps; counted in the RMS current.
    hold_time : float
        [s] ≥ 0.

    Returns
    -------
    list of DriveSizing
        One per joint; ``given`` is None for a joint without a drive, ``chosen`` None when no
        combination meets every limit.

    Raises
    ------
    ValueError
        On a trajectory of the wrong size, a non-positive duration or fewer than 2 samples.

    Examples
    --------
    >>> import limbsim
    >>> from limbsim.control import rest_to_rest
    >>> hand = limbsim.load("hand9")
    >>> rows = size_drives(hand, rest_to_rest(hand.q_zero, hand.q_zero + 1.0, 1.0), 1.0, samples=51)
    >>> rows[0].given.ok, rows[0].chosen.ok
    (False, True)
    """
    t, ref, tau = sampled_torques(robot, trajectory, duration, samples)
    holding = np.zeros(len(t), bool)
    if hold_torque is not None and hold_time > 0:
        # Two samples carry the hold's constant current over its whole time in the RMS (a step in t).
        hold_tau = robot.gravity(ref.q[-1]) + np.asarray(hold_torque, float)
        t = np.concatenate([t, t[-1] + np.array([1e-12, hold_time])])
        tau = np.vstack([tau, hold_tau, hold_tau])
        ref = type(ref)(np.vstack([ref.q, ref.q[-1:], ref.q[-1:]]), np.vstack([ref.qd, np.zeros((2, robot.n))]),
                        np.vstack([ref.qdd, np.zeros((2, robot.n))]))
        holding = np.concatenate([holding, [True, True]])
    usable = sorted((m for m in motors if m.electrical), key=lambda m: m.volume)
    by_ratio = sorted(gears, key=lambda g: g.ratio)
    rows = []
    for j, name in enumerate(robot.joint_names):
        frame = robot.description.frame(name)
        # The robot's τ carries its own Ia q̈; a candidate's N² J replaces it.
        bare = tau[:, j] - robot.rotor_inertia[j] * ref.qdd[:, j]
        given = None
        if frame.drive is not None:
            given = check_drive(frame.drive, bare + frame.drive.reflected_inertia * ref.qdd[:, j], ref.qd[:, j], t,
                                holding)
        chosen = None
        for motor in usable:
            for gear in by_ratio:
                d = motor.drive_train(gear)
                c = check_drive(d, bare + d.reflected_inertia * ref.qdd[:, j], ref.qd[:, j], t, holding)
                if c.ok:
                    chosen = c
                    break
            if chosen is not None:
                break
        rows.append(DriveSizing(name, given, chosen))
    return rows

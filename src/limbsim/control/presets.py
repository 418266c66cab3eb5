"""The theses' position-control set-ups: gains and grasp set-points per shipped robot.

- ``hand9``: seed 000 Table 2.1 (set-points 86°, 74°, 57° for the three joints of
  every finger: the ``power`` grip of :mod:`limbsim.control.grips`) and Table 2.2 (Kp, Kv of the computed-torque loop).
- ``arm15``: seed 002 Tables 3.2 (arm) and 3.3 (fingers; the index finger takes
  the middle finger's row, "Medio-índice").

The theses show the set-points as smooth polynomial curves from the rest posture
(seed 000 Fig. 3.1, seed 002 Fig. 3.4) without printing their timing; limbsim
uses one quintic rest-to-rest motion from q = 0 of :data:`MOVE_TIME` seconds
followed by a hold, the same choice for both robots.

For a robot without a thesis set-up, :func:`position_setup` returns generic
gains (ωn = 20 rad/s, ζ = 1) and the middle of every joint's range as the goal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import Robot
from .base import Controller
from .computed_torque import ComputedTorque
from .grips import grip_setpoint
from .pd_gravity import PDGravity
from .pid import PID
from .trajectory import Trajectory, hold, rest_to_rest

__all__ = ["PositionSetup", "position_setup", "CONTROLLERS", "MOVE_TIME", "HOLD_TIME", "PID_INTEGRAL_RATE"]

#: Controller kinds :meth:`PositionSetup.controller` builds.
CONTROLLERS = ("ctc", "pid", "pd-gravity")
#: Ki / Kp of the PID baseline [1/s]: the integral acts an order of magnitude slower than 1/Kv.
PID_INTEGRAL_RATE = 10.0

#: Duration of the rest-to-rest motion to the set-points [s] (our choice, see module docstring).
MOVE_TIME = 1.0
#: Hold at the set-points after the motion [s].
HOLD_TIME = 0.5

# The hand9 set-points of Table 2.1 are the power grip of limbsim.control.grips.
_HAND9 = {  # joint: (Kp, Kv) — seed 000 Table 2.2
    "middle_mcp": (1.6e6, 2e3), "middle_pip": (1.2e6, 2e3), "middle_dip": (1.2e5, 2e3),
    "index_mcp": (1.6e6, 2e3), "index_pip": (1.2e6, 2e3), "index_dip": (1.2e5, 2e3),
    "thumb_cmc": (0.8e6, 2e3), "thumb_mcp": (1.0e6, 2e3), "thumb_ip": (1.0e5, 2e3),
}
_ARM15_JOINTS = ["shoulder_flexion", "shoulder_abduction", "elbow_flexion", "forearm_pronation", "wrist_flexion",
                 "wrist_deviation", "middle_mcp", "middle_pip", "middle_dip", "index_mcp", "index_pip", "index_dip",
                 "thumb_cmc", "thumb_mcp", "thumb_ip"]
_ARM15_ORDER = [  # (set-point [rad], Kp, Kv) for _ARM15_JOINTS — seed 002 Tables 3.2 and 3.3
    (1.2, 1.4e6, 1980), (0.74, 7.0e5, 1900), (1.2, 7.6e5, 1000),          # shoulder flex., abd., elbow
    (1.2, 8.6e5, 1000), (0.74, 8.6e5, 1800), (0.087, 7.6e5, 1800),       # pronation, wrist flex., dev.
    (1.2, 2.0e6, 1900), (1.2, 3.0e6, 1980), (1.2, 3.0e6, 1980),          # middle MCP, PIP, DIP
    (1.2, 2.0e6, 1900), (1.2, 3.0e6, 1980), (1.2, 3.0e6, 1980),          # index (= middle, "Medio-índice")
    (1.2, 8.0e5, 1400), (1.2, 1.2e6, 2000), (1.2, 6.0e5, 2000),          # thumb CMC, MCP, IP
]


@dataclass(frozen=True)
class PositionSetup:
    """Gains and goal of a position-control run.

    Attributes
    ----------
    kp, kv : (n,) ndarray
        Computed-torque outer-loop gains [1/s²], [1/s].
    goal : (n,) ndarray
        Set-points [rad], before set-point limiting.
    source : str
        Where they come from.
    """

    kp: np.ndarray
    kv: np.ndarray
    goal: np.ndarray
    source: str

    def trajectory(self, start: np.ndarray, move_time: float = MOVE_TIME, hold_time: float = HOLD_TIME) -> Trajectory:
        """Quintic rest-to-rest from `start` to :attr:`goal` in `move_time`, then a hold of `hold_time` [s]."""
        motion = rest_to_rest(start, self.goal, move_time)
        return motion.then(hold(self.goal, hold_time)) if hold_time > 0 else motion

    def controller(self, kind: str, robot: Robot, model: Robot | None = None, law: str = "tracking",
                   tau_max=None) -> Controller:
        """A controller of `kind` for `robot` with this set-up's gains.

        ``"ctc"`` uses Kp, Kv as they are, with `model` (default `robot`) as its
        internal model. The decentralised baselines ``"pid"`` and ``"pd-gravity"``
        work in torque, so they get the same gains times each joint's effective
        inertia ``1 / (A⁻¹)_jj`` at the goal (the inertia the joint feels with the
        others free; the diagonal ``A_jj`` is larger and made the 10 kHz loop
        diverge): a lone joint without gravity then has the computed-torque
        loop's poles. The PID adds ``Ki = PID_INTEGRAL_RATE · Kp``. `tau_max` is the
        controllers' torque saturation (:class:`~limbsim.control.base.Controller`).
        """
        if kind not in CONTROLLERS:
            raise ValueError(f"kind must be one of {CONTROLLERS}, got {kind!r}")
        model = robot if model is None else model
        if kind == "ctc":
            return ComputedTorque(model, self.kp, self.kv, law=law, tau_max=tau_max)
        inertia = 1.0 / np.diag(np.linalg.inv(model.mass_matrix(np.clip(self.goal, robot.q_min, robot.q_max))))
        kp, kv = self.kp * inertia, self.kv * inertia
        if kind == "pid":
            return PID(kp, kv, PID_INTEGRAL_RATE * kp, n=robot.n, tau_max=tau_max)
        return PDGravity(model, kp, kv, tau_max=tau_max)


def position_setup(robot: Robot) -> PositionSetup:
    """The thesis's set-up for ``hand9`` or ``arm15``, a generic one otherwise.

    Examples
    --------
    >>> import limbsim
    >>> s = position_setup(limbsim.load("hand9"))
    >>> s.kp[:3].tolist(), round(float(s.goal[0]), 4)
    ([1600000.0, 1200000.0, 120000.0], 1.501)
    """
    if robot.name == "hand9" and set(robot.joint_names) == set(_HAND9):
        rows = np.array([_HAND9[j] for j in robot.joint_names], float)
        goal = grip_setpoint("power", robot.joint_names)
        return PositionSetup(rows[:, 0].copy(), rows[:, 1].copy(), goal,
                             "seed 000 Tables 2.1 (set-points) and 2.2 (gains)")
    if robot.name == "arm15" and robot.joint_names == _ARM15_JOINTS:
        rows = np.array(_ARM15_ORDER, float)
        return PositionSetup(rows[:, 1].copy(), rows[:, 2].copy(), rows[:, 0].copy(),
                             "seed 002 Tables 3.2 (arm) and 3.3 (fingers)")
    finite = np.isfinite(robot.q_min) & np.isfinite(robot.q_max)
    goal = np.where(finite, 0.5 * (np.nan_to_num(robot.q_min) + np.nan_to_num(robot.q_max)), 0.5)
    return PositionSetup(np.full(robot.n, 400.0), np.full(robot.n, 40.0), goal,
                         "generic: ωn = 20 rad/s, ζ = 1, goal at mid-range")

"""A joint's drive train: a DC motor, a gear (ratio and efficiencies) and an optional compliance.

A frame's ``drive`` table (``docs/model-format.md``, "Drive trains") describes what moves the
joint: a permanent-magnet DC motor (brushed, or brushless with block commutation seen from its
terminals) of torque constant K_t, back-EMF constant K_b, terminal resistance R, inductance L and
rotor inertia J, driving the joint through a transmission of ratio N (motor radians per joint
radian, or per metre for a prismatic joint driven by a pinion of radius r_p: N = 1/r_p) with
forward efficiency η_f (the motor drives the load) and backward efficiency η_b (the load drives the
motor). A self-locking gear (a worm or a lead screw whose lead angle is below the friction angle)
has η_b ≤ 0: the load cannot turn the motor, and a grip is held with the motor off.

The motor's electrical equation and the transmission (seed 001 eq 3.5.8 with the rack of Fig. 3.4
as the gear)::

    V = R i + L di/dt + K_b ω_m,      ω_m = N q̇
    τ_m = K_t i,                      τ_joint = η N τ_m

with η = η_f when the motor delivers power to the joint (τ_m q̇ ≥ 0) and η = 1/η_b when the joint
drives the motor. The rotor's inertia reaches the joint as N² J (the reflected inertia), which the
description adds to the joint's ``rotor_inertia`` so every dynamics algorithm sees it.

This module holds the data and its validation; :mod:`limbsim.dynamics.drive` maps commands
(voltage, current) to joint torque and joint motions to currents, voltages and power.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["DriveTrain", "DRIVE_LIMITS", "parse_drive", "drive_to_toml", "DRIVE_KEYS", "with_drives"]

#: Largest magnitude of each drive field a description may give (docs/model-format.md, Limits):
#: far beyond any prosthesis motor, they keep a broken file from overflowing to inf/NaN.
DRIVE_LIMITS = {
    "torque_constant": 1e3,        # [N·m/A]
    "back_emf_constant": 1e3,      # [V·s/rad]
    "resistance": 1e6,             # [Ω]
    "inductance": 1e3,             # [H]
    "rotor_inertia": 1e4,          # [kg·m²]
    "voltage_limit": 1e6,          # [V]
    "current_limit": 1e6,          # [A]
    "continuous_current": 1e6,     # [A]
    "speed_limit": 1e7,            # motor speed [rad/s]
    "ratio": 1e7,                  # [rad/rad or rad/m]
    "efficiency": 1.0,             # forward efficiency, in (0, 1]
    "efficiency_backward": 1.0,    # in [-1e3, 1]: ≤ 0 is self-locking
    "stiffness": 1e12,             # transmission stiffness at the joint [N·m/rad or N/m]
}
_TEXT_KEYS = ("motor", "gear", "source")
#: Every field a ``drive`` table may hold.
DRIVE_KEYS = frozenset(DRIVE_LIMITS) | frozenset(_TEXT_KEYS)


@dataclass(frozen=True)
class DriveTrain:
    """Motor, gear and transmission of one joint, SI units.

    Attributes
    ----------
    torque_constant : float
        K_t [N·m/A] > 0.
    resistance : float
        Terminal resistance R [Ω] > 0.
    back_emf_constant : float
        K_b [V·s/rad] > 0; in SI it equals K_t for an ideal motor (the default).
    inductance : float
        L [H] ≥ 0 (0: the current follows the voltage at once).
    rotor_inertia : float
        J of the rotor (and gear input) [kg·m²] ≥ 0.
    voltage_limit, current_limit, continuous_current : float
        Supply voltage [V], peak current [A] and the thermal (continuous) current rating [A]; ∞ when
        not given.
    speed_limit : float
        Largest motor speed [rad/s]; ∞ when not given.
    ratio : float
        N = ω_motor / q̇ [rad/rad or rad/m] > 0.
    efficiency : float
        Forward efficiency η_f in (0, 1].
    efficiency_backward : float
        Backward efficiency η_b ≤ 1; ≤ 0 means self-locking.
    stiffness : float
        Transmission stiffness seen at the joint [N·m/rad or N/m]; ∞ for a rigid transmission.
    motor, gear, source : str
        Free text: catalogue names and where the numbers come from.

    Examples
    --------
    >>> d = DriveTrain(torque_constant=0.01, resistance=2.0, rotor_inertia=1e-7, ratio=100.0,
    ...                efficiency=0.6, efficiency_backward=-0.2)
    >>> d.reflected_inertia, d.self_locking, d.stall_torque(6.0)
    (0.001, True, 1.7999999999999998)
    """

    torque_constant: float
    resistance: float
    back_emf_constant: float | None = None
    inductance: float = 0.0
    rotor_inertia: float = 0.0
    voltage_limit: float = math.inf
    current_limit: float = math.inf
    continuous_current: float = math.inf
    speed_limit: float = math.inf
    ratio: float = 1.0
    efficiency: float = 1.0
    efficiency_backward: float | None = None
    stiffness: float = math.inf
    motor: str = ""
    gear: str = ""
    source: str = ""

    def __post_init__(self):
        # K_b = K_t in SI for an ideal machine; η_b = η_f for a gear whose losses do not depend on the
        # direction of power flow (spur and planetary stages, to first order).
        if self.back_emf_constant is None:
            object.__setattr__(self, "back_emf_constant", self.torque_constant)
        if self.efficiency_backward is None:
            object.__setattr__(self, "efficiency_backward", self.efficiency)

    @property
    def reflected_inertia(self) -> float:
        """N² J: the rotor inertia seen at the joint [kg·m² or kg]."""
        return self.ratio**2 * self.rotor_inertia

    @property
    def self_locking(self) -> bool:
        """True when the load cannot drive the motor (η_b ≤ 0): the joint holds with no current."""
        return self.efficiency_backward <= 0

    @property
    def back_drivable(self) -> bool:
        """True when the load can turn the motor (η_b > 0)."""
        return not self.self_locking

    def stall_torque(self, voltage: float | None = None) -> float:
        """Joint torque at standstill for `voltage` (default the voltage limit), forward: η_f N K_t V / R."""
        v = self.voltage_limit if voltage is None else voltage
        return self.efficiency * self.ratio * self.torque_constant * v / self.resistance

    def continuous_torque(self) -> float:
        """Joint torque the thermal rating allows, forward: η_f N K_t I_cont [N·m or N]."""
        return self.efficiency * self.ratio * self.torque_constant * self.continuous_current


def parse_drive(value, where: str, fail, joint_type: str) -> DriveTrain | None:
    """Read a frame's ``drive`` table; report every problem through ``fail(where, message)``.

    Parameters
    ----------
    value : object
        The TOML value of the field (a table).
    where : str
        ``frame 'name'``, used in the messages.
    fail : callable(where, message)
        The validator's problem collector.
    joint_type : str
        The frame's type; a fixed frame takes no drive.

    Returns
    -------
    DriveTrain or None
        None when the table is unusable (the problems were reported).

    Examples
    --------
    >>> problems = []
    >>> parse_drive({"torque_constant": 0.01, "resistance": -1, "ratio": 10}, "frame 'j'",
    ...             lambda w, m: problems.append(f"{w}: {m}"), "revolute") is None
    True
    >>> problems
    ["frame 'j': field 'drive.resistance' must be > 0, got -1.0"]
    """
    if not isinstance(value, dict):
        fail(where, f"field 'drive' must be a table of motor and gear fields, got {value!r:.80}")
        return None
    if joint_type == "fixed":
        fail(where, "field 'drive' is given for a fixed frame, which has no joint to drive")
    for key in sorted(set(value) - DRIVE_KEYS):
        fail(where, f"field 'drive.{key}': unknown (allowed: {', '.join(sorted(DRIVE_KEYS))})")
    fields: dict = {}
    ok = True
    for key, bound in DRIVE_LIMITS.items():
        if key not in value:
            if key in ("torque_constant", "resistance"):
                fail(where, f"field 'drive.{key}' is missing")
                ok = False
            continue
        v = value[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            fail(where, f"field 'drive.{key}' must be a number, got {v!r:.80}")
            ok = False
            continue
        try:
            v = float(v)
        except OverflowError:
            v = math.inf
        lowest = -1e3 if key == "efficiency_backward" else -bound
        if not (math.isfinite(v) and lowest <= v <= bound):
            fail(where, f"field 'drive.{key}' must be finite and within [{lowest:g}, {bound:g}], got {v!r} "
                        "(docs/model-format.md, Limits)")
            ok = False
            continue
        positive = key not in ("inductance", "rotor_inertia", "efficiency_backward")
        if (positive and v <= 0) or (not positive and key != "efficiency_backward" and v < 0):
            fail(where, f"field 'drive.{key}' must be {'> 0' if positive else '>= 0'}, got {v!r}")
            ok = False
            continue
        fields[key] = v
    for key in _TEXT_KEYS:
        if key in value:
            if isinstance(value[key], str):
                fields[key] = value[key]
            else:
                fail(where, f"field 'drive.{key}' must be a string, got {value[key]!r:.80}")
    limits = [fields.get(k, math.inf) for k in ("continuous_current", "current_limit")]
    if limits[0] > limits[1]:
        fail(where, f"field 'drive.continuous_current' ({limits[0]:g} A) is above 'drive.current_limit' "
                    f"({limits[1]:g} A): the thermal rating cannot exceed the peak")
        ok = False
    return DriveTrain(**fields) if ok else None


def drive_to_toml(drive: DriveTrain, number, text) -> str:
    """The ``drive = {...}`` line of a frame, with `number` and `text` the writer's formatters.

    Only the fields that differ from their defaults are written, so the file reads back equal.
    """
    defaults = DriveTrain(torque_constant=drive.torque_constant, resistance=drive.resistance)
    parts = []
    for key in ("torque_constant", "resistance", *(k for k in DRIVE_LIMITS
                                                    if k not in ("torque_constant", "resistance"))):
        v = getattr(drive, key)
        if key == "back_emf_constant" and v == drive.torque_constant:
            continue
        if key == "efficiency_backward" and v == drive.efficiency:
            continue
        if v != getattr(defaults, key) or key in ("torque_constant", "resistance"):
            parts.append(f"{key} = {number(v)}")
    parts += [f"{key} = {text(getattr(drive, key))}" for key in _TEXT_KEYS if getattr(drive, key)]
    return "drive = { " + ", ".join(parts) + " }"


def with_drives(description, drives: dict):
    """A copy of a robot description with the drives of some joints replaced.

    Parameters
    ----------
    description : RobotDescription
    drives : dict of joint name -> DriveTrain
        Each joint's ``rotor_inertia`` becomes the drive's N² J.

    Returns
    -------
    RobotDescription

    Raises
    ------
    ValueError
        Naming a key that is not an actuated joint of the description.

    Examples
    --------
    >>> import limbsim
    >>> hand = limbsim.load("hand9")
    >>> d = DriveTrain(torque_constant=1e-3, resistance=10.0, rotor_inertia=1e-11, ratio=100.0)
    >>> with_drives(hand.description, {"middle_mcp": d}).frame("middle_mcp").rotor_inertia
    1e-07
    """
    actuated = {f.name for f in description.joints if f.coupling is None}
    unknown = sorted(set(drives) - actuated)
    if unknown:
        raise ValueError(f"drives: {unknown} are not actuated joints of {description.name!r} "
                         f"(joints: {sorted(actuated)})")
    frames = tuple(dataclasses.replace(f, drive=drives[f.name], rotor_inertia=drives[f.name].reflected_inertia)
                   if f.name in drives else f for f in description.frames)
    return dataclasses.replace(description, frames=frames)

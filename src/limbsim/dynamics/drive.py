"""The drive-train layer: motor voltage or current to joint torque, and joint motion to electrics.

Per joint with a :class:`~limbsim.models.drive_train.DriveTrain` (seed 001 eq 3.5.8, the DC motor
through a transmission of ratio N)::

    i = (V − K_b N q̇) / R                   (voltage command; quasi-static current, L di/dt = 0)
    τ_m = K_t i,   τ = η N τ_m,   η = η_f if τ_m q̇ ≥ 0 else 1/η_b

(the direction of power flow, τ_m q̇, is sampled once per control period: :meth:`DriveLayer.latch`)

A controller emits the voltage (or the current) and the simulator applies the resulting torque
at every integrator stage, so the back-EMF acts within a control period as it does on the real
motor (``limbsim.simulate(..., drive=DriveLayer(robot, "voltage"))``). A current command is what a
current-controlled amplifier delivers: the current asked for, limited to the motor's peak current
and to what the supply voltage can drive against the back-EMF.

The reverse direction, :func:`motor_demand`, turns a joint trajectory's torques and speeds into
motor torque, current, voltage (with L di/dt) and electrical power: the figures sizing and the
battery budget need. It resolves the gear's efficiency by the direction of power flow; at rest a
gear holds with any motor torque between η_b τ / N (the least its static friction allows, zero for
a self-locking gear, η_b ≤ 0) and τ / (η_f N) (``at_rest``).

Limits of the time-domain plant (said where they apply): the current is quasi-static (the
electrical time constant L/R of a micro-motor is 10–100 µs, below a 1 ms control period), the
transmission is rigid (``stiffness`` is reported by sizing, not simulated), the reflected inertia
N² J sits on the joint side of the gear losses, and a self-locking gear is refused by the plant
(its lock is a set-valued constraint; the holding budget uses it through :func:`motor_demand`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control.base import Controller
from ..control.trajectory import Reference
from ..models.drive_train import DriveTrain

__all__ = ["DriveLayer", "DriveCommand", "MotorDemand", "motor_demand", "COMMANDS", "drive_arrays", "time_integral"]

#: What a controller behind a :class:`DriveLayer` emits, per joint.
COMMANDS = ("voltage", "current", "torque")


def drive_arrays(drives) -> dict[str, np.ndarray]:
    """The drive fields of several joints as (n,) arrays keyed by field name.

    Examples
    --------
    >>> d = DriveTrain(torque_constant=0.01, resistance=2.0, ratio=50.0)
    >>> drive_arrays([d, d])["ratio"].tolist()
    [50.0, 50.0]
    """
    keys = ("torque_constant", "back_emf_constant", "resistance", "inductance", "rotor_inertia",
            "voltage_limit", "current_limit", "continuous_current", "speed_limit", "ratio", "efficiency",
            "efficiency_backward")
    return {k: np.array([getattr(d, k) for d in drives], dtype=float) for k in keys}


class DriveLayer:
    """Maps a per-joint motor command (V or A) and the joint speed to joint torque.

    Parameters
    ----------
    robot : Robot
        Every actuated joint must have a ``drive`` in its description (``command`` "torque"
        excepted, which passes torques through: the drive's inertia is in the robot either way).
    command : {"voltage", "current", "torque"}

    Raises
    ------
    ValueError
        For an unknown command, a joint without a drive (naming it), or a self-locking gear
        (η_b ≤ 0, naming the joint): the plant does not model the lock.

    Examples
    --------
    >>> import limbsim
    >>> arm = limbsim.load("arm15")
    >>> layer = DriveLayer(arm, "voltage")
    >>> tau = layer.joint_torque(np.full(arm.n, 1.0), np.zeros(arm.n))
    >>> bool(np.all(tau > 0))
    True
    """

    def __init__(self, robot, command: str = "voltage"):
        self._setup([robot.description.frame(name).drive for name in robot.joint_names], robot.joint_names,
                    command, f"robot {robot.name!r}")

    @classmethod
    def of_drives(cls, drives, command: str = "voltage", names=None) -> "DriveLayer":
        """A layer for a plant that is not a :class:`~limbsim.Robot` (a linkage), one drive per coordinate.

        Examples
        --------
        >>> d = DriveTrain(torque_constant=0.01, resistance=2.0, ratio=10.0)
        >>> DriveLayer.of_drives([d]).joint_torque(np.array([2.0]), np.array([0.0])).tolist()
        [0.1]
        """
        layer = cls.__new__(cls)
        names = [f"q{j}" for j in range(len(drives))] if names is None else list(names)
        layer._setup(list(drives), names, command, "the plant")
        return layer

    def _setup(self, drives, names, command: str, what: str) -> None:
        if command not in COMMANDS:
            raise ValueError(f"command must be one of {COMMANDS}, got {command!r}")
        self.command = command
        self.n = len(drives)
        self._direction = None
        if command != "torque":
            missing = [name for name, d in zip(names, drives) if d is None]
            if missing:
                raise ValueError(f"{what}: joints without a 'drive' cannot take a {command} command: {missing}")
            locking = [name for name, d in zip(names, drives) if d.self_locking]
            if locking:
                raise ValueError(f"{what}: the drives of {locking} are self-locking "
                                 "(efficiency_backward <= 0); the time-domain plant does not model the lock "
                                 "(limbsim.dynamics.drive module docstring)")
            a = drive_arrays(drives)
            self.kt, self.kb, self.R, self.N = a["torque_constant"], a["back_emf_constant"], a["resistance"], a["ratio"]
            self.eta_f, self.inv_eta_b = a["efficiency"], 1.0 / a["efficiency_backward"]
            self.v_max, self.i_max = a["voltage_limit"], a["current_limit"]
        self.drives = drives

    def current(self, u: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Motor current [A] for command `u` (V or A) at joint speed `qd`; (n,)."""
        emf = self.kb * self.N * qd
        if self.command == "voltage":
            return (np.clip(u, -self.v_max, self.v_max) - emf) / self.R
        # A current amplifier on a supply of v_max: the current it can push against the back-EMF.
        i = np.clip(u, -self.i_max, self.i_max)
        return np.clip(i, (-self.v_max - emf) / self.R, (self.v_max - emf) / self.R)

    def latch(self, qd: np.ndarray) -> None:
        """Sample the direction of power flow at joint speed `qd` (the simulator does it once per period).

        The gear's efficiency switches where τ_m q̇ changes sign; taken at every integrator stage, a
        joint holding a load at rest chatters between η_f and 1/η_b (a real gear's static friction
        holds it). Sampled with the command, at the control rate, the plant's efficiency is the one
        the controller's inverse (:meth:`command_for`) assumed.
        """
        self._direction = np.array(qd, dtype=float)

    def joint_torque(self, u: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Joint torque [N·m or N] the drives apply for command `u` at joint speed `qd`; (n,).

        The back-EMF uses `qd`; the efficiency the direction last :meth:`latch`-ed (`qd` if never).
        """
        if self.command == "torque":
            return u
        tau_m = self.kt * self.current(u, qd)
        direction = qd if self._direction is None else self._direction
        eta = np.where(tau_m * direction >= 0.0, self.eta_f, self.inv_eta_b)
        return eta * self.N * tau_m

    def command_for(self, tau: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The command (V or A) that makes the drives apply joint torque `tau` at speed `qd` (ideal, no limits)."""
        if self.command == "torque":
            return tau
        motoring = tau * qd >= 0.0
        tau_m = np.where(motoring, tau / (self.eta_f * self.N), tau / (self.inv_eta_b * self.N))
        i = tau_m / self.kt
        return i if self.command == "current" else self.R * i + self.kb * self.N * qd


class DriveCommand(Controller):
    """A joint-torque controller behind the drives: it emits the voltage or current for its torque.

    The wrapped controller's torque is turned into the drive command through the inverse of the
    motor's equation at the measured speed (:meth:`DriveLayer.command_for`); the simulator, given the
    same :class:`DriveLayer` as ``drive``, turns the command back into torque with the back-EMF
    of the moving joint and the supply's voltage (and the amplifier's current) limits.

    Parameters
    ----------
    inner : Controller
        Any joint-torque controller.
    layer : DriveLayer
        The drives the command is for.

    Examples
    --------
    A link (0.1 kg at 5 cm, turning in the horizontal plane) on a 0308 B motor through 256:1,
    voltage-commanded to 0.3 rad (the first commands exceed the 3 V supply: the plant clips them):

    >>> import dataclasses, limbsim
    >>> from limbsim.control import ComputedTorque, hold
    >>> from limbsim.dynamics.motors import DRIVE_CATALOGUE, GEARS
    >>> from limbsim.models.drive_train import with_drives
    >>> from limbsim.sim import simulate
    >>> from limbsim.models.description import parse_description
    >>> desc = parse_description('''
    ... [robot]
    ... name = "pendulum"
    ... angle_unit = "rad"
    ... [[frame]]
    ... name = "hinge"
    ... antecedent = "base"
    ... type = "revolute"
    ... limits = [-2, 2]
    ... mass = 0.1
    ... com = [0.05, 0, 0]
    ... ''')
    >>> robot = limbsim.Robot(with_drives(desc, {"hinge": DRIVE_CATALOGUE[1].drive_train(GEARS[4])}))
    >>> layer = DriveLayer(robot, "voltage")
    >>> ctrl = DriveCommand(ComputedTorque(robot, 400.0, 40.0), layer)
    >>> res = simulate(robot, ctrl, hold([0.3], 0.5), 0.5, q0=[0.0], drive=layer)
    >>> bool(abs(res.q[-1, 0] - 0.3) < 1e-3), res.meta["drive"]
    (True, 'voltage')
    """

    def __init__(self, inner: Controller, layer: DriveLayer):
        if inner.n != layer.n:
            raise ValueError(f"controller has {inner.n} joints, the drive layer {layer.n}")
        super().__init__(inner.n)
        self.inner, self.layer = inner, layer
        self.stateful = inner.stateful

    def reset(self) -> None:
        self.inner.reset()

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference) -> np.ndarray:
        return self.layer.command_for(self.inner.torque(t, q, qd, reference), qd)


@dataclass(frozen=True)
class MotorDemand:
    """Motor-side figures along a joint motion, arrays (m, n), SI units.

    Attributes
    ----------
    motor_torque, motor_speed : ndarray
        τ_m [N·m], ω_m = N q̇ [rad/s].
    current, voltage : ndarray
        i = τ_m / K_t [A], V = R i + L di/dt + K_b ω_m [V].
    power : ndarray
        Electrical power V i [W] (negative: the motor returns energy).
    """

    motor_torque: np.ndarray
    motor_speed: np.ndarray
    current: np.ndarray
    voltage: np.ndarray
    power: np.ndarray


def motor_demand(drives, tau, qd, t=None, at_rest: str = "motoring") -> MotorDemand:
    """Motor torque, current, voltage and power that produce joint torques `tau` at speeds `qd`.

    Parameters
    ----------
    drives : sequence of DriveTrain
        One per joint (n).
    tau, qd : (m, n) array_like
        Joint torques (inverse dynamics, reflected inertia included) [N·m or N] and speeds.
    t : (m,) array_like, optional
        Sample times [s], for L di/dt; without them the inductive voltage is left out.
    at_rest : {"motoring", "least"} or (m,) bool array_like
        The motor torque where q̇ = 0. A gear at rest holds anything between η_b τ / N and
        τ / (η_f N) by its static friction: "least" takes the lower end (the best a holding
        controller can do; zero for a self-locking gear), "motoring" the upper (what starts the
        load moving, and what limbsim's plant, which has no gear stiction, needs): sizing's default.
        A boolean array takes "least" on the samples it marks (a hold) and "motoring" elsewhere.

    Returns
    -------
    MotorDemand

    Examples
    --------
    Holding 0.5 N·m at rest through a 100:1 gear of K_t = 0.01 N·m/A, R = 2 Ω: back-drivable
    (η_b = 0.5) it needs 0.25 A and 0.125 W; self-locking, nothing:

    >>> d = DriveTrain(torque_constant=0.01, resistance=2.0, ratio=100.0, efficiency=0.6, efficiency_backward=0.5)
    >>> lock = DriveTrain(torque_constant=0.01, resistance=2.0, ratio=100.0, efficiency=0.4, efficiency_backward=-0.2)
    >>> [float(motor_demand([x], [[0.5]], [[0.0]], at_rest="least").power[0, 0]) for x in (d, lock)]
    [0.125, 0.0]
    """
    a = drive_arrays(drives)
    tau, qd = np.atleast_2d(np.asarray(tau, float)), np.atleast_2d(np.asarray(qd, float))
    if isinstance(at_rest, str):
        if at_rest not in ("motoring", "least"):
            raise ValueError(f"at_rest must be 'motoring', 'least' or a boolean mask, got {at_rest!r}")
        least = np.full((tau.shape[0], 1), at_rest == "least")
    else:
        least = np.asarray(at_rest, bool).reshape(-1, 1)
    N, eta_f, eta_b = a["ratio"], a["efficiency"], a["efficiency_backward"]
    # Power to the joint (τ q̇ > 0): the motor supplies τ / (η_f N). The joint drives the motor (τ q̇ < 0):
    # η_b τ / N, which for η_b ≤ 0 is a push the motor must add (a self-locking gear is driven both
    # ways). At rest the gear's static friction holds anything between the two: the least is η_b τ / N.
    rest = np.where(least, np.maximum(eta_b, 0.0) * tau / N, tau / (eta_f * N))
    tau_m = np.where(tau * qd > 0.0, tau / (eta_f * N), np.where(tau * qd < 0.0, eta_b * tau / N, rest))
    omega = N * qd
    current = tau_m / a["torque_constant"]
    voltage = a["resistance"] * current + a["back_emf_constant"] * omega
    if t is not None and len(np.atleast_1d(t)) > 1:
        voltage = voltage + a["inductance"] * np.gradient(current, np.asarray(t, float), axis=0)
    return MotorDemand(tau_m, omega, current, voltage, voltage * current)


def time_integral(x, t) -> float:
    """Trapezoidal ∫ x dt over samples at (non-uniform) times `t` (numpy ≥ 1.26 has no np.trapezoid).

    Examples
    --------
    >>> time_integral([0.0, 2.0, 2.0], [0.0, 1.0, 3.0])
    5.0
    """
    x, t = np.asarray(x, float), np.asarray(t, float)
    return float(np.sum(0.5 * (x[1:] + x[:-1]) * np.diff(t)))

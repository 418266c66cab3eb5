"""A simulated identification bench: what the sensors of a real one record while a controller runs.

The drive of joint j is a motor behind a gear of ratio N_j (motor turns per joint turn; motor
radians per metre for a prismatic joint) with torque constant K_t,j [N·m/A] on the motor side
and a lossless gear, so the joint torque is ``τ_j = N_j K_t,j i_j``. These three numbers are
the bench's (its TOML file gives them); the drive-train model of issue #19 can supply them
later (a gear efficiency would divide K_t). The robot description's ``rotor_inertia`` is taken
as already reflected to the joint side, so the gear changes the sensors, not the plant.

What is recorded, at the sampling rate f_s (also the controller's rate, zero-order hold):

- **encoder counts** on the motor shaft, ``c_j = round(N_j q_j / Δ_m)``, ``Δ_m = 2π / 2^bits``:
  the joint angle is quantised to ``Δ_m / N_j`` (behind a 100:1 gear, a 12-bit encoder
  resolves 1.5e-5 rad at the joint);
- **motor currents** ``i_m = τ / (N K_t)`` delayed by the transport delay d (a whole number
  of periods: the acquisition of the currents lags the encoder latch), plus a constant offset
  [A] and white Gaussian noise of standard deviation ``current_noise · RMS(i_j)``.

The controller in the loop (computed torque, or PD with gravity compensation, both with the
description as their model) sees only the encoder: the quantised angle and a velocity from its
backward differences through a first-order low-pass. The plant is the description plus the
bench's joint friction (viscous and Coulomb, with the set-valued stiction of
:mod:`limbsim.sim.friction`), integrated by :func:`limbsim.sim.simulator.simulate`.

The sensor noise does not act on the plant, and the quantisation is a function of the
trajectory, so one closed-loop run serves every noise draw (:func:`measure` draws the noise).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from ..control.base import Controller
from ..control.trajectory import Reference
from ..sim.friction import JointFriction

__all__ = ["BenchFileError", "BenchConfig", "BenchRecording", "ExcitationReference", "EncoderFeedback",
           "ClosedLoopRun", "run_closed_loop", "measure", "CONTROLLERS"]

#: Controllers the bench can run: the computed-torque tracking law (gains in 1/s², 1/s) or PD with
#: gravity compensation (gains in N·m/rad, N·m·s/rad).
CONTROLLERS = ("computed_torque", "pd_gravity")


class BenchFileError(ValueError):
    """A bench configuration or bench-data file that cannot be used; names the file and field or column."""

    def __init__(self, source, problems: list[str]):
        self.source, self.problems = str(source), list(problems)
        super().__init__(f"{self.source}: " + "; ".join(self.problems))


@dataclass(frozen=True)
class BenchConfig:
    """The bench: sensors, drive constants, controller and plant friction (module docstring).

    Per-joint fields take a number (every joint) or a list of n numbers.

    Attributes
    ----------
    rate : float
        Sampling and control rate f_s [Hz].
    duration : float
        Recorded time [s] (after `settle`).
    settle : float
        Time the loop runs before recording starts [s] (transients die out); ≥ `delay`.
    encoder_bits : int
        Motor-side encoder resolution: 2^bits counts per motor revolution.
    gear_ratio : float or list
        N_j, motor turns per joint turn (> 0).
    torque_constant : float or list
        K_t,j [N·m/A] (> 0).
    current_noise : float
        Standard deviation of the current noise, a fraction of each joint's RMS current (≥ 0).
    current_offset : float or list
        Constant current offset [A].
    delay : float
        Transport delay of the currents [s]; a whole number of sampling periods.
    controller : str
        One of :data:`CONTROLLERS`.
    kp, kv : float or list
        The controller's gains (units in :data:`CONTROLLERS`).
    velocity_cutoff : float
        Cut-off of the controller's velocity low-pass [Hz].
    viscous, coulomb : float or list
        Plant friction Fv [N·m·s/rad], Fc [N·m] added to the description's (≥ 0).
    seed : int
        Seed of the noise draws.
    """

    rate: float = 1000.0
    duration: float = 5.0
    settle: float = 0.5
    encoder_bits: int = 12
    gear_ratio: float | list = 100.0
    torque_constant: float | list = 0.01
    current_noise: float = 0.02
    current_offset: float | list = 0.0
    delay: float = 0.0
    controller: str = "computed_torque"
    kp: float | list = 400.0
    kv: float | list = 40.0
    velocity_cutoff: float = 100.0
    viscous: float | list = 0.0
    coulomb: float | list = 0.0
    seed: int = 0
    source: str = field(default="<bench>", compare=False)

    _PER_JOINT = ("gear_ratio", "torque_constant", "current_offset", "kp", "kv", "viscous", "coulomb")

    def __post_init__(self):
        problems = []
        positive = ("rate", "duration", "gear_ratio", "torque_constant", "velocity_cutoff")
        nonnegative = ("settle", "current_noise", "delay", "kp", "kv", "viscous", "coulomb")
        for name in positive + nonnegative + ("current_offset",):
            value = np.asarray(getattr(self, name), dtype=float) if _numeric(getattr(self, name)) else None
            if value is None or value.ndim > 1 or not np.all(np.isfinite(value)):
                problems.append(f"{name} must be a finite number or a list of numbers, got {getattr(self, name)!r}")
            elif name in positive and np.any(value <= 0):
                problems.append(f"{name} must be > 0, got {getattr(self, name)!r}")
            elif name in nonnegative and np.any(value < 0):
                problems.append(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if not isinstance(self.encoder_bits, int) or isinstance(self.encoder_bits, bool) or not 1 <= self.encoder_bits <= 40:
            problems.append(f"encoder_bits must be an integer 1..40, got {self.encoder_bits!r}")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool):
            problems.append(f"seed must be an integer, got {self.seed!r}")
        if self.controller not in CONTROLLERS:
            problems.append(f"controller must be one of {CONTROLLERS}, got {self.controller!r}")
        if not problems:
            for name in ("duration", "settle", "delay"):
                ticks = getattr(self, name) * self.rate
                if abs(ticks - round(ticks)) > 1e-6:
                    problems.append(f"{name} = {getattr(self, name)} s must be a whole number of sampling "
                                    f"periods (1/rate = {1 / self.rate:g} s)")
            if self.delay > self.settle:
                problems.append(f"delay ({self.delay} s) must not exceed settle ({self.settle} s)")
        if problems:
            raise BenchFileError(self.source, problems)

    @classmethod
    def from_toml(cls, path) -> "BenchConfig":
        """Read the ``[bench]`` table of a TOML file; every problem is named by its field.

        Raises
        ------
        BenchFileError
            Unreadable file, no ``[bench]`` table, an unknown field, or a bad value.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "bench.toml"
        >>> _ = p.write_text("[bench]\\ngear_ratio = -3\\n")
        >>> try:
        ...     BenchConfig.from_toml(p)
        ... except BenchFileError as e:
        ...     print(e.problems)
        ['gear_ratio must be > 0, got -3']
        """
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            raise BenchFileError(path, [f"cannot read: {exc}"]) from None
        table = data.get("bench")
        if not isinstance(table, dict):
            raise BenchFileError(path, ["no [bench] table"])
        known = {f.name for f in fields(cls)} - {"source"}
        unknown = sorted(set(table) - known)
        if unknown:
            raise BenchFileError(path, [f"unknown field(s) {unknown} in [bench]; fields are {sorted(known)}"])
        return cls(**table, source=str(path))

    def check_joints(self, n: int) -> None:
        """BenchFileError naming every per-joint field whose list does not have n entries."""
        problems = []
        for name in self._PER_JOINT:
            try:
                self.per_joint(name, n)
            except BenchFileError as exc:
                problems += exc.problems
        if problems:
            raise BenchFileError(self.source, problems)

    def per_joint(self, name: str, n: int) -> np.ndarray:
        """A per-joint field as an (n,) array; BenchFileError naming it if a list has the wrong length."""
        value = np.asarray(getattr(self, name), dtype=float)
        if value.ndim == 0:
            return np.full(n, float(value))
        if value.shape != (n,):
            raise BenchFileError(self.source, [f"{name} has {value.size} entries, the robot has {n} joints"])
        return value.copy()

    @property
    def period(self) -> float:
        """Sampling period 1/f_s [s]."""
        return 1.0 / self.rate

    def quantum(self, n: int) -> np.ndarray:
        """Joint-side encoder resolution ``2π / (2^bits N_j)`` [rad]; (n,)."""
        return 2 * np.pi / (2 ** self.encoder_bits * self.per_joint("gear_ratio", n))

    def torque_per_ampere(self, n: int) -> np.ndarray:
        """``N_j K_t,j`` [N·m/A]: joint torque of one ampere of motor current; (n,)."""
        return self.per_joint("gear_ratio", n) * self.per_joint("torque_constant", n)

    def friction(self, robot) -> JointFriction:
        """The plant's friction: the description's plus the bench's (breakaway = Coulomb)."""
        return JointFriction.of_robot_values(robot.viscous + self.per_joint("viscous", robot.n),
                                             robot.coulomb + self.per_joint("coulomb", robot.n))


def _numeric(value) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    return isinstance(value, (list, tuple, np.ndarray)) and all(
        isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool) for v in value)


@dataclass(frozen=True)
class BenchRecording:
    """What a bench records, sample by sample (the bench-data file's content).

    Attributes
    ----------
    t : (T,) ndarray
        Sample times [s], uniform.
    current : (T, n) ndarray
        Motor currents [A].
    counts : (T, n) ndarray of int, optional
        Motor-side encoder counts (give these or `angles`).
    angles : (T, n) ndarray, optional
        Joint angles [rad] when the bench records angles rather than counts.
    """

    t: np.ndarray
    current: np.ndarray
    counts: np.ndarray | None = None
    angles: np.ndarray | None = None

    def joint_angles(self, config: BenchConfig) -> np.ndarray:
        """Joint angles [rad]: the recorded angles, or counts times the joint-side resolution; (T, n)."""
        if self.angles is not None:
            return np.asarray(self.angles, float)
        return np.asarray(self.counts, float) * config.quantum(self.current.shape[1])


class ExcitationReference:
    """A :class:`~limbsim.dynamics.identification.FourierExcitation` as a controller's reference.

    Duck-types :class:`~limbsim.control.trajectory.Trajectory` for the simulator (``n``, ``evaluate``).
    """

    def __init__(self, excitation):
        self.excitation = excitation
        self.n = excitation.a.shape[0]

    def evaluate(self, t) -> Reference:
        q, qd, qdd = self.excitation(t)
        return Reference(q[0], qd[0], qdd[0]) if np.ndim(t) == 0 else Reference(q, qd, qdd)


class EncoderFeedback(Controller):
    """Wraps a controller so it sees what the encoder gives: quantised angles, differenced velocity.

    Parameters
    ----------
    inner : Controller
    quantum : (n,) ndarray
        Joint-side encoder resolution [rad].
    rate : float
        The control rate [Hz] (the velocity is the backward difference over a period).
    velocity_cutoff : float
        Cut-off of the first-order low-pass on that difference [Hz].
    """

    stateful = True

    def __init__(self, inner: Controller, quantum, rate: float, velocity_cutoff: float):
        super().__init__(inner.n, inner.tau_max)
        self.inner, self.quantum, self.rate = inner, np.asarray(quantum, float), float(rate)
        self.alpha = 1.0 - math.exp(-2 * math.pi * velocity_cutoff / rate)
        self.reset()

    def reset(self) -> None:
        self.inner.reset()
        self._previous, self._velocity = None, None

    def torque(self, t, q, qd, reference):
        measured = np.round(q / self.quantum) * self.quantum
        if self._previous is None:
            self._velocity = np.array(reference.qd, float)  # the loop starts on the reference
        else:
            self._velocity = self._velocity + self.alpha * ((measured - self._previous) * self.rate - self._velocity)
        self._previous = measured
        return self.inner.torque(t, measured, self._velocity, reference)


def bench_controller(robot, config: BenchConfig) -> Controller:
    """The bench's control law with the description as its model (no encoder: see :class:`EncoderFeedback`)."""
    from ..control.computed_torque import ComputedTorque
    from ..control.pd_gravity import PDGravity

    kp, kv = config.per_joint("kp", robot.n), config.per_joint("kv", robot.n)
    model = robot.copy()  # the controller's Pinocchio data must not be the plant's
    return ComputedTorque(model, kp=kp, kv=kv) if config.controller == "computed_torque" else PDGravity(model, kp, kv)


@dataclass(frozen=True)
class ClosedLoopRun:
    """The plant's side of a bench run, before the sensors' noise (:func:`measure` adds it).

    Attributes
    ----------
    t : (T,) ndarray
        Recorded sample times from 0 [s].
    q : (T, n) ndarray
        True joint positions at the samples.
    tau : (T, n) ndarray
        Joint torque commanded at each sample and held over the following period [N·m].
    tau_before : (d, n) ndarray
        The d = delay·rate torques before the first sample (the delayed currents start with them).
    tracking_rms : (n,) ndarray
        RMS tracking error along the record [rad].
    """

    t: np.ndarray
    q: np.ndarray
    tau: np.ndarray
    tau_before: np.ndarray
    tracking_rms: np.ndarray


def run_closed_loop(robot, excitation, config: BenchConfig, friction: JointFriction | None = None,
                    encoder: bool = True) -> ClosedLoopRun:
    """Run the bench's controller on `robot` along `excitation` (module docstring).

    Parameters
    ----------
    robot : Robot
        The plant (its description, plus the bench friction).
    excitation : FourierExcitation
    config : BenchConfig
    friction : JointFriction, optional
        The plant's friction; default :meth:`BenchConfig.friction`.
    encoder : bool
        False feeds the controller the true state (the simulation of an instrument, IDIM-IV).

    Returns
    -------
    ClosedLoopRun
    """
    from ..sim.simulator import simulate

    law = bench_controller(robot, config)
    controller = EncoderFeedback(law, config.quantum(robot.n), config.rate, config.velocity_cutoff) if encoder else law
    settle, ticks = round(config.settle * config.rate), round(config.duration * config.rate)
    delay = round(config.delay * config.rate)
    result = simulate(robot, controller, ExcitationReference(excitation), (settle + ticks) / config.rate,
                      control_rate=config.rate, step=config.period,
                      friction=config.friction(robot) if friction is None else friction, limit_to_ranges=False)
    window = slice(settle, settle + ticks)
    error = result.q[window] - result.q_ref[window]
    return ClosedLoopRun(np.arange(ticks) * config.period, result.q[window], result.tau[window],
                         result.tau[settle - delay: settle], np.sqrt(np.mean(error ** 2, axis=0)))


def measure(run: ClosedLoopRun, config: BenchConfig, rng: np.random.Generator) -> BenchRecording:
    """The sensors' record of a closed-loop run: encoder counts and delayed, offset, noisy currents.

    Examples
    --------
    >>> import numpy as np
    >>> run = ClosedLoopRun(np.arange(4) * 1e-3, np.full((4, 1), 0.1), np.arange(4.0)[:, None],
    ...                     np.array([[-1.0]]), np.zeros(1))
    >>> cfg = BenchConfig(delay=0.001, current_noise=0.0, gear_ratio=1.0, torque_constant=2.0, encoder_bits=4)
    >>> rec = measure(run, cfg, np.random.default_rng(0))
    >>> rec.current[:, 0].tolist(), rec.counts[:, 0].tolist()      # τ/(N K_t) one sample late; 0.1/(2π/16)
    ([-0.5, 0.0, 0.5, 1.0], [0, 0, 0, 0])
    """
    n = run.q.shape[1]
    counts = np.round(run.q / config.quantum(n)).astype(np.int64)
    torque = np.vstack([run.tau_before, run.tau])[: len(run.t)]  # sample k sees τ[k − d]
    current = torque / config.torque_per_ampere(n)
    sigma = config.current_noise * np.sqrt(np.mean(current ** 2, axis=0))
    noisy = current + config.per_joint("current_offset", n) + rng.normal(size=current.shape) * sigma
    return BenchRecording(run.t.copy(), noisy, counts=counts)

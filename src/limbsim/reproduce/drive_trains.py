"""Report rows "drive trains": hand9 and arm15 through motors and gears, and the battery cost of a grasp.

Part of the position-control section. Seed 002 §2.7 picks each joint's motor by the torque
Γ = I·α alone (Table 2.16, direct drive: no gear is printed). Here

- the thesis's Table 2.16 motors as direct drives (``[frame.drive]`` of hand9.toml and
  arm15.toml) are checked against their voltage, current, thermal and speed limits along the
  set-point motion (``limbsim size``);
- the motor + gear ``limbsim size --back-drivable`` picks is put in the plant: the computed-torque
  controller commands motor voltages (:class:`~limbsim.dynamics.drive.DriveCommand`), and the
  plant applies the torque of the motor's electrical equation with its back-EMF, the gear's
  efficiency and the reflected inertia N² J; the tracking error is judged against the theses' bounds;
- a hand9 power grasp (approach, hold for T seconds pressing 5 N per fingertip, release) is costed
  in battery energy with back-drivable gears and with self-locking ones
  (:mod:`limbsim.dynamics.grasp_energy`).
"""

from __future__ import annotations

import numpy as np

from .. import Robot, load
from ..control.grips import grip
from ..control.presets import position_setup
from ..control.trajectory import rest_to_rest
from ..dynamics.drive import DriveCommand, DriveLayer, motor_demand
from ..dynamics.drive_sizing import size_drives
from ..dynamics.grasp_energy import grasp_cycle_energy
from ..dynamics.motors import GEARS
from ..models.drive_train import with_drives
from ..sim import SimulationDiverged, simulate
from ..viz.energy import plot_grasp_energy
from .report import Comparison, ReportContext, fmt

__all__ = ["drive_rows", "sized_robot", "grip_torque", "HOLD_TIMES", "GRIP_FORCE"]

BACK_DRIVABLE = tuple(g for g in GEARS if g.back_drivable)
SELF_LOCKING = tuple(g for g in GEARS if not g.back_drivable)
#: Hold times of the energy figure [s].
HOLD_TIMES = (0.0, 5.0, 10.0, 20.0, 30.0, 60.0)
#: Force each gripping fingertip presses while holding [N] (hand9's "medium" preset, Smaby 2004).
GRIP_FORCE = 5.0


def sized_robot(robot: Robot, trajectory, duration: float, gears, samples: int = 201, **hold):
    """(robot with the picked drives, sizing rows); ValueError naming joints nothing serves.

    `hold`: ``hold_torque`` and ``hold_time`` of :func:`~limbsim.dynamics.drive_sizing.size_drives`."""
    rows = size_drives(robot, trajectory, duration, samples=samples, gears=gears, **hold)
    unserved = [r.joint for r in rows if r.chosen is None]
    if unserved:
        raise ValueError(f"{robot.name}: no catalogue motor + gear meets every limit at {unserved}")
    return Robot(with_drives(robot.description, {r.joint: r.chosen.drive for r in rows})), rows


def grip_torque(robot: Robot, grip_name: str, force: float) -> np.ndarray:
    """Joint torques Σ Jᵀ f that press each gripping fingertip `force` [N] toward the tips' centroid."""
    g = grip(robot, grip_name)
    q = g.q(robot.joint_names)
    hand = robot.description.hand
    tips = [hand.finger(name).tip for name in (g.fingers or hand.finger_names)]
    points = np.array([robot.frame_pose(q, tip)[:3, 3] for tip in tips])
    centre = points.mean(axis=0)
    tau = np.zeros(robot.n)
    for tip, p in zip(tips, points):
        direction = (centre - p) / np.linalg.norm(centre - p)
        tau += robot.jacobian(q, tip)[:3].T @ (force * direction)
    return tau


def _tracking_rows(name: str, ctx: ReportContext) -> list[Comparison]:
    robot = load(name)
    setup = position_setup(robot)
    start = np.clip(robot.q_zero, robot.q_min, robot.q_max)
    move, hold_time = (1.0, 0.1) if ctx.quick else (1.0, 0.5)
    motion = setup.trajectory(start, move, 0.0)
    thesis_rows = size_drives(robot, motion, move, samples=101 if ctx.quick else 201)
    flagged = [r.joint for r in thesis_rows if r.given is not None and not r.given.ok]
    rows = [Comparison(
        f"{name}: Table 2.16 motors as direct drives: joints violating voltage, current, thermal or speed limits",
        "Table 2.16 (motors chosen by Γ = I·α, no gear)", f"{len(flagged)} of {robot.n}: {', '.join(flagged)}",
        None, "electrical data: 0308 B datasheet; the other sizes ASSUMED (limbsim.dynamics.motors)")]
    driven, sized = sized_robot(robot, motion, move, BACK_DRIVABLE, samples=101 if ctx.quick else 201)
    layer = DriveLayer(driven, "voltage")
    from .position_control import ACCEPT  # the bounds the rigid runs are judged by (imported late: no cycle)

    limit = ACCEPT[name]
    try:
        res = simulate(driven, DriveCommand(setup.controller("ctc", driven), layer),
                       setup.trajectory(start, move, hold_time), move + hold_time, drive=layer)
        err = float(res.max_abs_error().max())
        v_lim = np.array([r.chosen.drive.voltage_limit for r in sized])
        within = bool(np.all(np.abs(res.tau) <= v_lim * (1 + 1e-12)))
        value, agrees = f"{fmt(err)}; commands within the supply: {'yes' if within else 'no'}", err <= limit and within
    except SimulationDiverged as exc:
        value, agrees = f"diverged at t = {exc.time:.4g} s", False
    picks = sorted({f"{r.chosen.drive.motor.split(' (')[0]} + {r.chosen.drive.gear}" for r in sized})
    rows.append(Comparison(
        f"{name}: computed torque through the picked drive trains (voltage command, back-EMF, gear efficiency, "
        "N²J), max |e| [rad]", f"≤ {limit:g} rad (the thesis's bound, as without drives)", value, agrees,
        "picked by `limbsim size --back-drivable`: " + "; ".join(picks)))
    return rows


def _energy(ctx: ReportContext) -> tuple[list[Comparison], tuple[str, str]]:
    hand = load("hand9")
    q_open = np.clip(hand.q_zero, hand.q_min, hand.q_max)
    q_grip = grip(hand, "power").q(hand.joint_names)
    move = 1.0
    approach = rest_to_rest(q_open, q_grip, move)
    samples = 101 if ctx.quick else 201
    tau_grip = grip_torque(hand, "power", GRIP_FORCE)
    variants = {"back-drivable (planetary)": BACK_DRIVABLE, "self-locking (worm)": SELF_LOCKING}
    cycles, rows = {}, []
    for label, gears in variants.items():
        # Sized for the motion and the longest hold: the holding current is a thermal load.
        robot, sized = sized_robot(hand, approach, move, gears, samples=samples, hold_torque=tau_grip,
                                   hold_time=max(HOLD_TIMES))
        drives = [r.chosen.drive for r in sized]

        def cycle(T, robot=robot):
            return grasp_cycle_energy(robot, q_open, q_grip, move, T, tau_grip, samples=samples)

        cycles[label] = cycle
        e10 = cycle(10.0)
        hold_i = motor_demand(drives, (hand.gravity(q_grip) + tau_grip)[None, :], np.zeros((1, hand.n)),
                              at_rest="least").current[0]
        thermal = np.abs(hold_i) / np.array([d.continuous_current for d in drives])
        rows.append(Comparison(
            f"hand9 power grasp, {label}: battery energy per cycle with a 10 s hold "
            f"(approach / hold / release) [J]", "— (not in the theses)",
            f"{fmt(e10.total)} ({fmt(e10.approach)} / {fmt(e10.hold)} / {fmt(e10.release)}); hold power "
            f"{fmt(e10.hold_power * 1e3)} mW", None,
            f"{GRIP_FORCE:g} N per fingertip; holding current / continuous rating, worst joint "
            f"{thermal.max():.2f}; the battery takes nothing back from a generating motor"))
    file = "drive_grasp_energy_hand9.png"
    plot_grasp_energy(cycles, HOLD_TIMES, f"hand9 power grasp, {GRIP_FORCE:g} N per fingertip: battery energy "
                      "with back-drivable and self-locking gears", ctx.out_dir / file)
    return rows, (file, "hand9 power grasp: battery power along a cycle and energy per cycle against the hold "
                        "time, back-drivable vs self-locking gears")


def drive_rows(ctx: ReportContext) -> tuple[list[Comparison], list[tuple[str, str]]]:
    """The drive-train rows and figure of the position-control section."""
    ctx.progress("position control: drive trains")
    rows = _tracking_rows("hand9", ctx) + _tracking_rows("arm15", ctx)
    energy, figure = _energy(ctx)
    return rows + energy, [figure]

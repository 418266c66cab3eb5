"""Report section "Position control": computed-torque tracking of both theses, with baselines.

hand9 (seed 000 §2.1.1 and §3.1): set-points of Table 2.1, gains of Table 2.2,
polynomial set-points as in Fig. 3.1; thesis result "errores ... no superando el
orden de 10⁻⁵ radianes" (Fig. 3.2). arm15 (seed 002 §3.2.2): gains and set-points
of Tables 3.2–3.3; thesis result "errores ... del orden de 6×10⁻⁵" (Figs 3.5–3.10).

Each robot is run

- with limbsim's computed torque (tracking law with q̈^d feed-forward, 1 kHz
  zero-order hold): the main result, per joint;
- with the thesis's own outer loop as printed, evaluated continuously as in
  Simulink: seed 000 eq 2.7 (no q̈^d, "pd"), seed 002 eq 3.7 with erratum 5
  (``−Kv q̇``, "pd_damping");
- with the internal model's inertial parameters off by ±20 %;
- with a decentralised PID instead (no model), at 1 kHz and 10 kHz.
"""

from __future__ import annotations

import numpy as np

from .. import load
from ..control.internal_model import perturbed_model
from ..control.presets import position_setup
from ..control.trajectory import hold
from ..dynamics.sizing import size_actuators
from .drive_trains import drive_rows
from .thesis_tables import THESIS_TABLE_2_16
from ..sim import SimulationDiverged, simulate
from ..viz.tracking import plot_error_comparison, plot_errors, plot_references
from .report import Comparison, ReportContext, Section, fmt

THESIS = {
    "hand9": (1e-5, "below 1e-5 rad (seed 000 §3.1, Fig. 3.2)"),
    "arm15": (6e-5, "of the order of 6e-5 rad (seed 002 §3.2.2, Figs 3.5–3.10)"),
}
THESIS_LAWS = {
    "hand9": [("pd", "eq 2.7 as printed")],
    "arm15": [("pd_damping", "eq 3.7 with erratum 5, −Kv q̇"), ("pd", "eq 3.7 with erratum 5's Kv (q̇^d − q̇)")],
}
#: arm15 is accepted at the thesis's order of magnitude, ≤ 1e-4 rad (issue 3).
ACCEPT = {"hand9": 1e-5, "arm15": 1e-4}


def _run(robot, controller, trajectory, duration, **kwargs):
    """(max |e| per joint, result or None, divergence message)."""
    try:
        res = simulate(robot, controller, trajectory, duration, **kwargs)
        return res.max_abs_error(), res, ""
    except SimulationDiverged as exc:
        return np.full(robot.n, np.nan), None, f"diverged at t = {exc.time:.4g} s"


def _robot_section(name: str, ctx: ReportContext) -> tuple[list[Comparison], list[tuple[str, str]], list[str]]:
    robot = load(name)
    setup = position_setup(robot)
    move, hold_time = (1.0, 0.1) if ctx.quick else (1.0, 0.5)
    duration = move + hold_time
    trajectory = setup.trajectory(np.clip(robot.q_zero, robot.q_min, robot.q_max), move, hold_time)
    thesis_value, thesis_text = THESIS[name]
    comparisons, figures, notes = [], [], []
    runs: dict[str, np.ndarray] = {}

    ctx.progress(f"position control: {name} computed torque, 1 kHz")
    err, main, _ = _run(robot, setup.controller("ctc", robot), trajectory, duration)
    runs["CTC, 1 kHz ZOH"] = err
    for j, joint in enumerate(robot.joint_names):
        comparisons.append(Comparison(
            f"{name} {joint}: max |e| computed torque, 1 kHz [rad]", thesis_text, fmt(err[j]),
            bool(err[j] < ACCEPT[name])))
    for prefix, plot in (("references", plot_references), ("errors", plot_errors)):
        file = f"position_{name}_{prefix}.png"
        plot(main, ctx.out_dir / file)
        figures.append((file, f"{name}: {prefix} of computed-torque tracking at 1 kHz "
                              f"({setup.source}; quintic set-points over {move:g} s)"))

    for law, law_text in THESIS_LAWS[name][:1] if ctx.quick else THESIS_LAWS[name]:
        ctx.progress(f"position control: {name} thesis law {law}, continuous")
        err, _, msg = _run(robot, setup.controller("ctc", robot, law=law), trajectory, duration, control_rate=None)
        runs[f"CTC {law}, continuous"] = err
        comparisons.append(Comparison(
            f"{name}: worst joint max |e|, thesis outer loop ({law_text}), continuous [rad]", thesis_text,
            msg or f"{fmt(np.max(err))} ({robot.joint_names[int(np.argmax(err))]})",
            None if msg else bool(np.max(err) < ACCEPT[name]),
            "no q̈^d feed-forward: the error is driven by the reference itself"))

    for scale in (0.8, 1.2):
        for rate in ((1000.0,) if ctx.quick else (1000.0, None)):
            label = f"CTC model ×{scale:g}, {'1 kHz' if rate else 'continuous'}"
            ctx.progress(f"position control: {name} {label}")
            ctrl = setup.controller("ctc", robot, model=perturbed_model(robot, scale))
            err, _, msg = _run(robot, ctrl, trajectory, duration, control_rate=rate)
            runs[label] = err
            comparisons.append(Comparison(f"{name}: worst joint max |e|, {label} [rad]", "not studied",
                                          msg or fmt(np.max(err)), None, "inertial parameters of the model ×"
                                          f"{scale:g} (masses, inertias, rotors)"))
    for rate in (1000.0,) if ctx.quick else (1000.0, 10000.0):
        label = f"PID, {rate / 1000:g} kHz"
        ctx.progress(f"position control: {name} {label}")
        err, _, msg = _run(robot, setup.controller("pid", robot), trajectory, duration, control_rate=rate)
        runs[label] = err
        comparisons.append(Comparison(f"{name}: worst joint max |e|, {label} [rad]",
                                      "PID presented (seed 000 eq 2.2), not simulated", msg or fmt(np.max(err)),
                                      None, "gains: CTC gains × 1/(A⁻¹)_jj at the goal, Ki = 10 Kp"))
    file = f"position_{name}_comparison.png"
    plot_error_comparison(runs, robot.joint_names, ctx.out_dir / file, f"{name}: max tracking error per joint",
                          threshold=thesis_value)
    figures.append((file, f"{name}: maximum tracking error per joint for every controller variant"))
    if main.meta["limited_joints"]:
        notes.append(f"{name}: set-points limited to the joint range for {', '.join(main.meta['limited_joints'])}.")
    return comparisons, figures, notes


def _sizing_rows(ctx: ReportContext) -> list[Comparison]:
    """arm15 actuator sizing (seed 002 §2.7) along the Table 3.2–3.3 set-point motion."""
    ctx.progress("position control: arm15 actuator sizing")
    arm = load("arm15")
    setup = position_setup(arm)
    at_rest = size_actuators(arm, hold(arm.q_zero, 0.1), 0.1, samples=2)
    moving = size_actuators(arm, setup.trajectory(arm.q_zero, 1.0, 0.0), 1.0, samples=201 if ctx.quick else 1001)
    rows = []
    for rest, move in zip(at_rest, moving):
        inertia, alpha, torque = THESIS_TABLE_2_16[move.joint]
        rows.append(Comparison(
            f"arm15 {move.joint}: carried inertia A_jj − Ia at q = 0 [kg·m²]", f"Table 2.15: {fmt(inertia)}",
            fmt(rest.carried_inertia), None, f"{100 * (rest.carried_inertia / inertia - 1):+.0f} %"))
        motor = move.motor.name.split(" (")[0] if move.motor else "none in Table 2.16"
        rows.append(Comparison(
            f"arm15 {move.joint}: peak / RMS torque along the 1 s set-point motion [N·m]; motor",
            f"Table 2.16: I·α = {fmt(torque)} (α = {alpha} rad/s²)",
            f"{fmt(move.peak_torque)} / {fmt(move.rms_torque)}; {motor}", None,
            "inverse dynamics with gravity and coupling; the thesis's I·α has neither"))
    return rows


def run(ctx: ReportContext) -> Section:
    """Computed-torque tracking of hand9 and arm15 next to the theses' errors; arm15 sizing."""
    comparisons, figures, notes = [], [], []
    for name in ("hand9", "arm15"):
        c, f, n = _robot_section(name, ctx)
        comparisons += c
        figures += f
        notes += n
    comparisons += _sizing_rows(ctx)
    drive_comparisons, drive_figures = drive_rows(ctx)
    comparisons += drive_comparisons
    figures += drive_figures
    text = (
        "Closed-loop simulation of the plant's forward dynamics (Pinocchio ABA, rotor inertias included) "
        "driven by computed torque with the theses' gains (seed 000 Table 2.2; seed 002 Tables 3.2–3.3) "
        "towards their set-points (Table 2.1; Tables 3.2–3.3) along one quintic rest-to-rest motion from q = 0 "
        "followed by a hold (the theses do not print the timing of their polynomial set-points). "
        "The main rows use limbsim's computed torque with acceleration feed-forward at 1 kHz with zero-order "
        "hold; with an exact model its error comes only from sampling. The theses' outer loops as printed "
        "(seed 000 eq 2.7 and seed 002 eq 3.7 with erratum 5) have no q̈^d term, so their error scales with "
        "the reference acceleration over Kp (or Kv q̇^d over Kp): these rows run continuously, as in Simulink.\n\n"
        "Sampling matters with these gains: Kv·T = 2000 × 1 ms = 2 puts the sampled double integrator on "
        "its stability limit (a closed-loop pole at z = −1), so a model whose inertias are 20 % too large "
        "(effective Kv·T = 2.4) diverges at 1 kHz while it is stable in continuous time; the decentralised "
        "PID, which sees the coupled inertia through its gains, needs a faster loop still. Nothing was tuned: "
        "every gain is the thesis's.\n\n"
        "Actuator sizing (seed 002 §2.7, Tables 2.15–2.16; `limbsim size arm15`): the carried inertia of each "
        "joint is the diagonal of the mass matrix less the rotor, next to the CAD composites of Table 2.15; the "
        "torques are the inverse dynamics along the set-point motion, next to the thesis's I·α, with the "
        "smallest Table 2.16 motor that covers peak and RMS torque.\n\n"
        "Drive trains (issue 19; limbsim.dynamics.drive, reproduce/drive_trains.py): the Table 2.16 motors are "
        "the shipped descriptions' drives, direct (the thesis prints no gear); along the same motion their "
        "currents and voltages are checked against the motors' limits (electrical data of the 0308 B from its "
        "datasheet, of the other sizes assumed by a stated rule). With the motor + gear `limbsim size "
        "--back-drivable` picks, the computed-torque controller commands motor voltages and the plant applies "
        "the motor's torque with its back-EMF, the gear's efficiency and the reflected inertia N²J. A hand9 power "
        "grasp is costed in battery energy with back-drivable and with self-locking gears: a self-locking gear "
        "holds with no current, so its cycle costs the same whatever the hold time."
        + ("\n\n" + " ".join(notes) if notes else "")
    )
    return Section(title="Position control: computed torque (seed 000 §3.1, seed 002 §3.2)", text=text,
                   comparisons=comparisons, figures=figures)

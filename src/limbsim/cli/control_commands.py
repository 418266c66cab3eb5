"""``limbsim track``, ``limbsim size``, ``limbsim scale``: position control, actuator sizing, scaling."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer
from rich.table import Table
from rich.text import Text

from ..control.computed_torque import LAWS
from ..control.presets import CONTROLLERS, HOLD_TIME, MOVE_TIME, position_setup
from ..io import start_output_set, write_manifest
from ..sim import INTEGRATORS, SimulationDiverged, simulate
from .common import console, fail, plain, load_robot, output_errors, progress_bar, require_choice
from .main import app

#: Default final position error [rad or m] under which ``limbsim track`` calls a joint on its set-point.
REACH_TOLERANCE = 1e-3


@app.command()
def track(
    robot: str = typer.Argument(..., help="Shipped robot name or a .toml file."),
    controller: str = typer.Option("ctc", "--controller", "-c", help=f"One of {', '.join(CONTROLLERS)}."),
    duration: float = typer.Option(MOVE_TIME + HOLD_TIME, "--duration", help="Simulated time [s]."),
    move_time: float = typer.Option(None, "--move-time",
                                    help=f"Time of the quintic motion to the set-points [s] (default {MOVE_TIME:g}, "
                                         "at most --duration)."),
    rate: float = typer.Option(1000.0, "--rate", help="Control rate with zero-order hold [Hz]; 0 = continuous."),
    law: str = typer.Option("tracking", "--law", help=f"Computed-torque outer loop: {', '.join(LAWS)}."),
    integrator: str = typer.Option("rk4", "--integrator", help=f"One of {', '.join(INTEGRATORS)}."),
    out: Path = typer.Option(Path("track"), "--out", "-o", help="Directory for figures, CSV and NPZ."),
    tolerance: float = typer.Option(REACH_TOLERANCE, "--tolerance",
                                    help="Final |q − q^d| [rad or m] under which a joint counts as on its set-point."),
    drive: str = typer.Option("torque", "--drive",
                              help="What the controller commands: torque, or the motor voltage or current of "
                                   "each joint's drive (the plant applies the motor's torque, back-EMF included)."),
) -> None:
    """Track the thesis's set-points (Tables 2.1–2.2 / 3.2–3.3) and report the errors."""
    from ..dynamics.drive import COMMANDS, DriveCommand, DriveLayer

    r = load_robot(robot)
    require_choice("--controller", controller, CONTROLLERS)
    require_choice("--drive", drive, COMMANDS)
    require_choice("--law", law, LAWS)
    require_choice("--integrator", integrator, INTEGRATORS)
    if not (np.isfinite(duration) and duration > 0):
        fail(f"--duration: must be a positive number of seconds, got {duration}")
    if move_time is None:
        move_time = min(MOVE_TIME, duration)
    if not (np.isfinite(move_time) and 0 < move_time <= duration):
        fail(f"--move-time: must be in (0, --duration], got {move_time}")
    if not (np.isfinite(tolerance) and tolerance > 0):
        fail(f"--tolerance: must be a positive error, got {tolerance}")
    if not (np.isfinite(rate) and rate >= 0):
        fail(f"--rate: must be >= 0 Hz (0 = continuous), got {rate}")
    if rate == 0 and controller == "pid":
        fail("--rate: the PID has an integrator and needs a control rate > 0")
    tick = rate if rate > 0 else 1000.0
    if abs(round(duration * tick) - duration * tick) > 1e-6:
        fail(f"--duration: must be a whole number of periods of 1/{tick:g} s, got {duration}")
    setup = position_setup(r)
    start = np.clip(r.q_zero, r.q_min, r.q_max)
    trajectory = setup.trajectory(start, move_time, duration - move_time)
    model = None
    if rate > 0 and controller == "ctc":
        uncompensated = _warn_coulomb_per_period(r, start, 1.0 / rate, tolerance)
        if uncompensated:   # their compensation would make the loop diverge (sampled_friction)
            from ..dynamics.sampled_friction import without_friction
            from ..robot import Robot

            model = Robot(without_friction(r.description, uncompensated, coulomb_only=True))
    ctrl = setup.controller(controller, r, model=model, law=law)
    layer = None
    if drive != "torque":
        try:
            layer = DriveLayer(r, drive)
        except ValueError as exc:
            fail(f"--drive: {exc}")
        ctrl = DriveCommand(ctrl, layer)
    with output_errors("--out", out):  # before simulating: a bad --out should not cost the whole run
        out.mkdir(parents=True, exist_ok=True)
    console.print(f"{r.name}: {controller} ({setup.source}), {duration:g} s at "
                  f"{'continuous control' if rate == 0 else f'{rate:g} Hz'}, integrator {integrator}")
    with progress_bar() as bar:
        task = bar.add_task("simulating", total=1.0)
        try:
            result = simulate(r, ctrl, trajectory, duration, control_rate=rate or None, integrator=integrator,
                              progress=lambda f: bar.update(task, completed=f), drive=layer)
            diverged = None
        except SimulationDiverged as exc:
            result, diverged = exc.result, exc
    from ..viz.tracking import save_standard_figures  # matplotlib only when figures are drawn

    with output_errors("--out", out):
        start_output_set(out)
        files = [result.save_csv(out / "track.csv"), result.save_npz(out / "track.npz")]
        if len(result.t) > 1:
            files += save_standard_figures(result, out)
        files.append(write_manifest(out, files, "complete" if diverged is None else f"diverged: {diverged}"))
    if diverged is not None:
        fail(f"{diverged} — partial log written to {out}", code=1)
    table = Table(title=f"{r.name}: tracking with {controller}")
    command = {"torque": "peak |τ| [N·m]", "voltage": "peak |V| [V]", "current": "peak |i| [A]"}[drive]
    for col in ("joint", "set-point [°]", "max |e| [rad]", "RMS e [rad]", command):
        table.add_column(col, justify="right")
    for j, name in enumerate(r.joint_names):
        table.add_row(name, f"{np.degrees(result.q_ref[-1, j]):.2f}", f"{result.max_abs_error()[j]:.3e}",
                      f"{result.rms_error()[j]:.3e}", f"{result.peak_torque()[j]:.3e}")
    console.print(table)
    console.print(_reach_status(r.joint_names, result.error[-1], tolerance))
    if layer is not None:
        limit = layer.v_max if drive == "voltage" else layer.i_max
        over = [name for j, name in enumerate(r.joint_names) if result.peak_torque()[j] > limit[j]]
        if over:
            console.print(Text.assemble(("the motors saturate", "bold red"), f": the controller asked for more than "
                                        f"the drive's {drive} limit at {plain(', '.join(over))} (`limbsim size` "
                                        "checks the drives and picks motors and gears that meet their limits)"))
    if result.meta["limited_joints"]:
        console.print(f"set-points limited to the joint range: {', '.join(result.meta['limited_joints'])}")
    console.print("wrote " + ", ".join(str(f) for f in files))


def _warn_coulomb_per_period(r, q: np.ndarray, period: float, tolerance: float) -> list[str]:
    """Warn, naming the joints, when a sampled loop cannot compensate a joint's Coulomb friction; their names.

    Compensation held over a period T that mismatches the plant's friction (a stick/slip change
    inside the period) leaves up to F̂c uncompensated for T, which moves joint j by
    ``½ F̂c T² (A⁻¹)_jj`` [rad] (:func:`~limbsim.dynamics.sampled_friction.coulomb_kick`); beyond
    `tolerance` that kick dominates the tracking error, and at a large fraction of a radian it makes
    the loop diverge, so ``track`` leaves those joints' Coulomb friction uncompensated.
    """
    from ..dynamics.sampled_friction import coulomb_kick

    kick = coulomb_kick(r, q, period)
    bad = [(name, k) for name, k in zip(r.joint_names, kick) if k > tolerance]
    if bad:
        console.print(Text.assemble(
            ("warning: Coulomb friction too large for this control rate", "bold red"),
            f": one period of mis-compensation, ½ F̂c T² (A⁻¹)_jj, moves "
            f"{plain(', '.join(f'{name} ({k:.3g})' for name, k in bad))} rad (> {tolerance:g}); the controller "
            "does not compensate these joints' Coulomb friction (sampled, it would make the loop diverge), so "
            "expect them to stick short of their set-points (raise --rate, or check the description's coulomb "
            "and inertia: limbsim import --friction drop)"))
    return [name for name, _ in bad]


def _reach_status(joint_names: list[str], final_error: np.ndarray, tolerance: float) -> Text:
    """One line saying whether every joint ended within `tolerance` of its set-point, naming those that did not."""
    missed = [f"{name} ({abs(e):.3g})" for name, e in zip(joint_names, final_error) if not abs(e) <= tolerance]
    if not missed:
        worst = float(np.max(np.abs(final_error)))
        return Text.assemble(("set-points reached", "green"),
                             f": final max |e| = {worst:.3e} ≤ {tolerance:g} (--tolerance)")
    return Text.assemble((f"warning: {len(missed)} of {len(joint_names)} joints did not reach their set-point",
                          "bold red"), f" (final |e| > {tolerance:g}, --tolerance): {plain(', '.join(missed))}")


@app.command()
def size(
    robot: str = typer.Argument(..., help="Shipped robot name or a .toml file."),
    move_time: float = typer.Option(MOVE_TIME, "--move-time", help="Time of the quintic motion to the set-points [s]."),
    catalogue: Path = typer.Option(None, "--catalogue", help="Motor catalogue CSV (default: seed 002 Table 2.16)."),
    out: Path = typer.Option(None, "--out", "-o", help="Also write the table as CSV here."),
    back_drivable: bool = typer.Option(False, "--back-drivable",
                                       help="Pick only back-drivable gears (the simulator refuses self-locking ones)."),
) -> None:
    """Size the actuators along the set-point motion: torque, speed, power, motor; per joint the drive
    train's current, voltage, electrical power and heat, and a motor + gear meeting every limit."""
    from ..dynamics.drive_sizing import size_drives
    from ..dynamics.motors import DRIVE_CATALOGUE, GEARS, THESIS_CATALOGUE, read_catalogue
    from ..dynamics.sizing import size_actuators
    from .drive_table import DRIVE_CSV_COLUMNS, drive_csv_fields, drive_tables
    from ..reproduce.thesis_tables import thesis_sizing
    from ..io import atomic_write_text

    r = load_robot(robot)
    if not (np.isfinite(move_time) and move_time > 0):
        fail(f"--move-time: must be a positive number of seconds, got {move_time}")
    motors = THESIS_CATALOGUE
    if catalogue is not None:
        try:
            motors = read_catalogue(catalogue)
        except (OSError, ValueError) as exc:
            fail(f"--catalogue: {exc}")
    setup = position_setup(r)
    start = np.clip(r.q_zero, r.q_min, r.q_max)
    rows = size_actuators(r, setup.trajectory(start, move_time, 0.0), move_time, catalogue=motors)
    electric = [m for m in motors if m.electrical] or list(DRIVE_CATALOGUE)
    gears = [g for g in GEARS if g.back_drivable] if back_drivable else GEARS
    drive_rows = size_drives(r, setup.trajectory(start, move_time, 0.0), move_time, motors=electric, gears=gears)
    assumed = {m.name: m.assumed for m in electric}.get
    published = thesis_sizing(r)  # the thesis's I·α column, for the shipped robot it comes from
    table = Table(title=f"{r.name}: actuator sizing along the set-point motion ({move_time:g} s)")
    columns = ("joint", "peak|τ| N·m", "RMS τ N·m", "peak|q̇| rad/s", "peak|P| W", "Ia kg·m²",
               "I·α N·m", "thesis I·α", "motor")
    for col in columns:
        table.add_column(col, justify="right")
    lines = [",".join(["joint", "peak_torque", "rms_torque", "peak_speed", "peak_power", "rotor_inertia",
                       "carried_inertia", "i_alpha", "thesis_i_alpha", "motor", *DRIVE_CSV_COLUMNS])]
    for s, drive_row in zip(rows, drive_rows):
        thesis = published.get(s.joint)
        motor = s.motor.name.split(" (")[0] if s.motor else "none covers it"
        table.add_row(s.joint, f"{s.peak_torque:.3e}", f"{s.rms_torque:.3e}", f"{s.peak_speed:.3g}",
                      f"{s.peak_power:.3e}", f"{s.rotor_inertia:.2e}", f"{s.i_alpha:.3e}",
                      f"{thesis[2]:.3e}" if thesis else "—", motor)
        lines.append(",".join([s.joint, *(f"{v:.6e}" for v in (s.peak_torque, s.rms_torque, s.peak_speed,
                                                                s.peak_power, s.rotor_inertia, s.carried_inertia,
                                                                s.i_alpha)),
                               f"{thesis[2]:.6e}" if thesis else "", f'"{motor}"',
                               *drive_csv_fields(drive_row, assumed)]))
    console.print(table)
    console.print("I·α: carried inertia max A_jj − Ia times the peak acceleration (seed 002 §2.7); peak |τ| "
                  "includes gravity and coupling, which the thesis's estimate leaves out.")
    given, chosen, flags = drive_tables(drive_rows, r.name)
    for t in (given, chosen):
        if t is not None:
            console.print(t)
    for flag in flags:
        console.print(flag)
    if any(assumed(d.chosen.drive.motor) for d in drive_rows if d.chosen):
        console.print("Some picked motors have ASSUMED electrical data (limbsim.dynamics.motors: the thesis prints "
                      "none); the 0308 B and 3564 B are datasheet values.")
    if out is not None:
        with output_errors("--out", out):
            atomic_write_text(out, "\n".join(lines) + "\n")
        console.print(f"wrote {out}")


@app.command()
def scale(
    robot: str = typer.Argument(..., help="The arm to scale: a shipped robot name or a .toml file with a "
                                "[segments] section."),
    upper_arm: float = typer.Option(None, "--upper-arm", help="Upper-arm length [m] (default Phantom 0.3253)."),
    forearm: float = typer.Option(None, "--forearm", help="Forearm length [m] (default Phantom 0.2457)."),
    hand: float = typer.Option(None, "--hand", help="Hand length, wrist to middle fingertip [m] (default 0.1885)."),
    body_mass: float = typer.Option(None, "--body-mass", help="Body mass [kg]; omitted: keep the density."),
    out: Path = typer.Option(..., "--out", "-o", help="The new description (.toml)."),
) -> None:
    """Fit the arm to a person's segment lengths (seed 002 Tables 2.1–2.2) and write a new description."""
    from ..io import atomic_write_text
    from ..models.description import ModelFileError, parse_description
    from ..models.scaling import PHANTOM, body_mass_problem, length_problem, scaled_arm_toml, segment_lengths

    r = load_robot(robot)
    lengths = {"upper_arm": upper_arm, "forearm": forearm, "hand": hand}
    kwargs = {}
    for key, value in lengths.items():
        if value is None:
            continue
        if problem := length_problem(key, value):
            fail(f"--{key.replace('_', '-')}: {problem}")
        kwargs[key] = value
    if body_mass is not None:
        if problem := body_mass_problem(body_mass):
            fail(f"--body-mass: {problem}")
        kwargs["body_mass"] = body_mass
    try:
        before = segment_lengths(r)  # the loaded Robot, not two more Pinocchio builds of its description
        text = scaled_arm_toml(r, **kwargs)
        scaled = parse_description(text, source=str(out))  # validate before writing
    except ModelFileError as exc:
        fail(f"the scaled description is not valid: {exc}", code=1)
    except ValueError as exc:
        fail(f"ROBOT: {exc}")
    with output_errors("--out", out):
        atomic_write_text(out, text)
    after = segment_lengths(scaled)
    table = Table(title=f"{r.name} → {scaled.name}")
    for col in ("segment", "before [m]", "after [m]", "requested [m]"):
        table.add_column(col, justify="right")
    for seg in before:
        table.add_row(seg, f"{before[seg]:.5f}", f"{after[seg]:.5f}", f"{kwargs.get(seg, PHANTOM[seg]):.5f}")
    console.print(table)
    mass = lambda d: sum(f.mass for f in d.frames)  # noqa: E731
    console.print(f"mass {mass(r.description):.4f} kg → {mass(scaled):.4f} kg; wrote {out}")

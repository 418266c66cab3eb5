"""The drive-train part of ``limbsim size``: the description's drives checked, and the catalogue's pick."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text

from .common import plain

__all__ = ["drive_tables", "DRIVE_CSV_COLUMNS", "drive_csv_fields"]

#: Columns ``limbsim size --out`` appends for the drive trains.
DRIVE_CSV_COLUMNS = (
    "given_drive", "given_peak_current", "given_rms_current", "given_thermal", "given_peak_voltage",
    "given_peak_power", "given_back_drivable", "given_violations",
    "chosen_motor", "chosen_gear", "chosen_ratio", "chosen_peak_current", "chosen_rms_current", "chosen_thermal",
    "chosen_peak_voltage", "chosen_peak_power", "chosen_back_drivable", "chosen_assumed_data",
)


def _figures(c) -> list[str]:
    return [f"{c.peak_current:.3g}", f"{c.rms_current:.3g}", f"{c.thermal:.2f}", f"{c.peak_voltage:.3g}",
            f"{c.peak_power:.3g}", "yes" if c.back_drivable else "no (self-locking)"]


def drive_tables(rows, robot_name: str) -> tuple[Table | None, Table, list[Text]]:
    """Rich tables of :func:`~limbsim.dynamics.drive_sizing.size_drives` rows, and the flags to print.

    Returns
    -------
    (given, chosen, flags)
        ``given`` is None when no joint has a drive; ``flags`` one red line per joint whose drive
        violates a limit, and per joint that no catalogue combination serves.
    """
    figures = ("peak I A", "RMS I A", "RMS/I_cont", "peak V", "peak P W", "back-drivable")
    given = None
    if any(r.given is not None for r in rows):
        given = Table(title=f"{robot_name}: the description's drive trains along the motion")
        for col in ("joint", "motor + gear", *figures, "limits"):
            given.add_column(col, justify="right")
        for r in rows:
            if r.given is None:
                given.add_row(r.joint, "no drive", *[""] * 7)
                continue
            d = r.given.drive
            verdict = Text("met", "green") if r.given.ok else Text("; ".join(r.given.violations), "red")
            given.add_row(r.joint, plain(f"{d.motor or 'motor'} + {d.gear or f'{d.ratio:g}:1'}"),
                          *_figures(r.given), verdict)
    chosen = Table(title=f"{robot_name}: motor + gear from the catalogue meeting torque, speed, voltage and "
                         "thermal limits (smallest motor, then lowest ratio)")
    for col in ("joint", "motor", "gear", *figures):
        chosen.add_column(col, justify="right")
    flags = []
    for r in rows:
        if r.given is not None and not r.given.ok:
            flags.append(Text.assemble((f"{r.joint}: the given drive violates ", "bold red"),
                                       plain("; ".join(r.given.violations))))
        if r.chosen is None:
            chosen.add_row(r.joint, Text("none meets every limit", "red"), *[""] * 7)
            flags.append(Text(f"{r.joint}: no catalogue motor + gear meets every limit", "bold red"))
            continue
        d = r.chosen.drive
        chosen.add_row(r.joint, plain(d.motor.split(" (")[0]), plain(d.gear), *_figures(r.chosen))
    return given, chosen, flags


def drive_csv_fields(row, assumed) -> list[str]:
    """The :data:`DRIVE_CSV_COLUMNS` values of one joint; `assumed(motor_name)` says if its data are assumed."""
    out = []
    g = row.given
    if g is None:
        out += [""] * 8
    else:
        out += [f'"{g.drive.motor} + {g.drive.gear}"', *(f"{v:.6e}" for v in (
            g.peak_current, g.rms_current, g.thermal, g.peak_voltage, g.peak_power)),
            str(g.back_drivable).lower(), f'"{"; ".join(g.violations)}"']
    c = row.chosen
    if c is None:
        out += [""] * 10
    else:
        out += [f'"{c.drive.motor}"', f'"{c.drive.gear}"', f"{c.drive.ratio:g}", *(f"{v:.6e}" for v in (
            c.peak_current, c.rms_current, c.thermal, c.peak_voltage, c.peak_power)),
            str(c.back_drivable).lower(), str(assumed(c.drive.motor)).lower()]
    return out

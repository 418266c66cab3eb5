"""``limbsim import``: a URDF or MJCF file to a robot description (TOML)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer

from .. import ModelFileError
from ..io import atomic_write_text
from ..models.hand import derive_hand
from ..models.importer import IMPORT_SUFFIXES, import_robot
from ..models.toml_writer import description_to_toml
from ..dynamics.sampled_friction import coulomb_kick, without_friction
from .common import console, fail, output_errors, require_choice
from .main import app

FRICTION_CHOICES = ("keep", "drop")
#: Control period [s] and joint kick [rad or m] of the import report's friction note (``limbsim track``'s defaults).
NOTE_PERIOD, NOTE_KICK = 1e-3, 1e-3


@app.command("import")
def import_command(
    file: Path = typer.Argument(..., help=f"A URDF or MJCF file ({', '.join(IMPORT_SUFFIXES)})."),
    root: str = typer.Option(None, "--root", help="Keep the subtree below this link (URDF) or body (MJCF); "
                                                  "everything above becomes the base placement."),
    lock: list[str] = typer.Option(None, "--lock", help="Hold this joint at 0 as a fixed frame (repeatable)."),
    output: Path = typer.Option(None, "-o", "--output", help="Description to write (default: <file stem>.toml)."),
    friction: str = typer.Option("keep", "--friction", help="keep: the file's joint damping and friction; drop: "
                                 "write 0 (simulator-tuned values that no sampled controller can compensate)."),
) -> None:
    """Write the Khalil–Kleinfinger description of a URDF/MJCF robot (the rule: docs/import.md)."""
    if file.suffix.lower() not in IMPORT_SUFFIXES:
        fail(f"FILE {file}: expected a {', '.join(IMPORT_SUFFIXES)} file")
    require_choice("--friction", friction, FRICTION_CHOICES)
    try:
        desc = import_robot(file, root, tuple(lock or ()))
    except (ModelFileError, FileNotFoundError) as exc:
        fail(str(exc))
    if friction == "drop":
        desc = without_friction(desc, [f.name for f in desc.joints])
    output = output or Path(file.stem + ".toml")
    hand = derive_hand(desc)  # written out so that the fingers, contacts and grips can be edited
    text = description_to_toml(desc, header=f"Imported by limbsim from {file.name}; conversion rule: docs/import.md",
                               relative_to=output.resolve().parent, hand=hand)
    with output_errors("--output", output):
        atomic_write_text(output, text)
    console.print(f"wrote {output} ({len(desc.joints)} joints, {len(desc.frames)} frames, "
                  f"{len(desc.visuals)} visual meshes"
                  + (f", a [hand] section derived from the tree: fingers {', '.join(hand.finger_names)}" if hand else "")
                  + ")", highlight=False)
    as_given = [f.name for f in desc.frames if f.inertia_as_given]
    if as_given:
        console.print(f"note: the file's inertia of {', '.join(as_given)} violates the triangle inequality; "
                      f"kept as given (inertia_as_given = true)", highlight=False)
    coupled = [f"{f.name} ← {f.coupling.leader}" for f in desc.joints if f.coupling is not None]
    if coupled:
        console.print(f"note: {len(coupled)} coupled joint(s) (follower ← leader): {', '.join(coupled)}; "
                      f"{len(desc.joints) - len(coupled)} actuated", highlight=False)
    _note_friction(desc)


def _note_friction(desc) -> None:
    """Say which joints carry more Coulomb friction than a 1 kHz loop can compensate for their inertia."""
    from ..robot import Robot

    robot = Robot(desc)
    q = np.clip(robot.q_zero, robot.q_min, robot.q_max)
    kick = coulomb_kick(robot, q, NOTE_PERIOD)
    bad = [f"{name} ({k:.2g} rad)" for name, k in zip(robot.joint_names, kick) if k > NOTE_KICK]
    if bad:
        console.print(f"note: the file's Coulomb friction (up to {robot.coulomb.max():g} N·m) is more than a "
                      f"{1 / NOTE_PERIOD:g} Hz loop can compensate on these joints' inertia: one period of "
                      f"mis-compensation, ½ Fc T² (A⁻¹)_jj, moves {', '.join(bad)}; simulator-tuned values? "
                      "limbsim track leaves it uncompensated (the joints stick); --friction drop writes 0",
                      highlight=False)

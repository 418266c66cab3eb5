"""Write a :class:`RobotDescription` back to the TOML format of ``docs/model-format.md``.

Angles are written in radians and every float with ``repr``, so reading the file
back gives exactly the same description (a round trip).
"""

from __future__ import annotations

import math

import numpy as np

from .control_preset import control_to_toml
from .description import RobotDescription
from .drive_train import drive_to_toml
from .hand import hand_to_toml
from .segments import segments_to_toml
from .visual import visuals_toml

__all__ = ["description_to_toml"]


def _num(x: float) -> str:
    return repr(float(x))


def _vec(values) -> str:
    return "[" + ", ".join(_num(v) for v in values) + "]"


def _str(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def description_to_toml(desc: RobotDescription, header: str = "", relative_to=None, hand=None) -> str:
    """The TOML text of a description (angles in radians), with its ``[hand]``, ``[control]`` and ``[segments]``.

    Parameters
    ----------
    desc : RobotDescription
    header : str
        Comment lines put at the top (without the ``#``).
    relative_to : str or Path, optional
        Folder the file will be in: visual mesh paths are written relative to it (default: absolute).
    hand : Hand, optional
        The ``[hand]`` section to write; default the description's own. Pass
        ``limbsim.models.hand.derive_hand(desc)`` to write an imported hand's derived
        section, so that it can be edited.

    Examples
    --------
    >>> import limbsim
    >>> from limbsim.models.description import parse_description
    >>> hand = limbsim.load("hand9").description
    >>> parse_description(description_to_toml(hand)).frames == hand.frames
    True
    """
    hand = desc.hand if hand is None else hand
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines += ["[robot]", f"name = {_str(desc.name)}"]
    if desc.title:
        lines.append(f"title = {_str(desc.title)}")
    if desc.source:
        lines.append(f"source = {_str(desc.source)}")
    lines += ['angle_unit = "rad"', f"gravity = {_vec(desc.gravity)}", "", "[base]",
              "rotation = [" + ", ".join(_vec(row) for row in np.asarray(desc.base_rotation)) + "]",
              f"translation = {_vec(desc.base_translation)}"]
    for f in desc.frames:
        lines += ["", "[[frame]]", f"name = {_str(f.name)}", f"antecedent = {_str(f.antecedent)}",
                  f'type = "{f.joint_type}"']
        for key in ("gamma", "b", "alpha", "d", "theta", "r"):
            if getattr(f, key) != 0.0:
                lines.append(f"{key} = {_num(getattr(f, key))}")
        if f.is_joint:
            lines.append(f"limits = {_vec([f.lower, f.upper])}")
            for key in ("velocity_limit", "effort_limit"):
                if math.isfinite(getattr(f, key)):
                    lines.append(f"{key} = {_num(getattr(f, key))}")
        if f.mass or any(f.com) or any(f.inertia):
            lines += [f"mass = {_num(f.mass)}", f"com = {_vec(f.com)}", f"inertia = {_vec(f.inertia)}"]
        if f.inertia_as_given:
            lines.append("inertia_as_given = true")
        if f.is_joint:
            # A drive carries the rotor inertia (its N² J): writing both would be refused on reading.
            for key in ("viscous", "coulomb") if f.drive else ("rotor_inertia", "viscous", "coulomb"):
                if getattr(f, key):
                    lines.append(f"{key} = {_num(getattr(f, key))}")
            if f.drive is not None:
                lines.append(drive_to_toml(f.drive, _num, _str))
        if f.coupling is not None:
            c = f.coupling
            lines.append(f"coupling = {{ leader = {_str(c.leader)}, ratio = {_num(c.ratio)}, offset = {_num(c.offset)} }}")
        if f.note:
            lines.append(f"note = {_str(f.note)}")
    lines += visuals_toml(desc.visuals, relative_to)
    if hand is not None:
        lines += hand_to_toml(hand, _num, _str)
    if desc.control is not None:
        lines += control_to_toml(desc.control, _num, _str)
    if desc.segments is not None:
        lines += segments_to_toml(desc.segments, _str)
    return "\n".join(lines) + "\n"

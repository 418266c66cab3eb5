"""Contact points: fingertips and points at a distance along a phalanx (seed 000 Appendix B).

In Khalil–Kleinfinger frames a phalanx runs along the x axis of its joint frame
(the next joint sits at ``d`` along x), so the point at a distance ``r`` from the
joint of frame j is ``(r, 0, 0)`` in frame j: Appendix B's points A, B, C at
``r_a``, ``r_b``, ``r_c`` from joints q1, q2, q3 (eqs B.5–B.10).
"""

from __future__ import annotations

from dataclasses import dataclass


__all__ = ["ContactPoint", "fingertip", "phalanx_point", "finger_points"]


@dataclass(frozen=True)
class ContactPoint:
    """A point fixed in a robot frame that may touch the environment.

    Attributes
    ----------
    name : str
        Unique label (``"middle_tip"``, ``"middle_pip@0.5"``).
    frame : str
        The robot frame the point is fixed in.
    point : (3,) tuple
        Coordinates in that frame [m].
    """

    name: str
    frame: str
    point: tuple = (0.0, 0.0, 0.0)


def fingertip(robot, finger: str) -> ContactPoint:
    """The tip of `finger` (its ``<finger>_tip`` frame origin).

    Examples
    --------
    >>> import limbsim
    >>> fingertip(limbsim.load("hand9"), "index").frame
    'index_tip'
    """
    frame = f"{finger}_tip"
    robot.frame_id(frame)
    return ContactPoint(frame, frame)


def _phalanx_length(robot, frame: str) -> float:
    children = [f for f in robot.description.frames if f.antecedent == frame]
    if len(children) != 1:
        raise ValueError(f"frame {frame!r} has {len(children)} child frames; a phalanx has exactly one")
    return float(children[0].d)


def phalanx_point(robot, frame: str, r: float) -> ContactPoint:
    """The point at distance `r` [m] from the joint of `frame` along its phalanx (Appendix B).

    Raises
    ------
    ValueError
        If `frame` is unknown or `r` is outside ``[0, phalanx length]``.

    Examples
    --------
    >>> import limbsim
    >>> phalanx_point(limbsim.load("hand9"), "middle_pip", 0.02).point
    (0.02, 0.0, 0.0)
    """
    robot.frame_id(frame)
    length = _phalanx_length(robot, frame)
    if not (0.0 <= r <= length):
        raise ValueError(f"r must be within the phalanx of {frame!r} [0, {length}] m, got {r}")
    return ContactPoint(f"{frame}@{r:.4g}", frame, (float(r), 0.0, 0.0))


def finger_points(robot, finger: str, fractions=(0.5,)) -> list[ContactPoint]:
    """Points at `fractions` of each phalanx of `finger` and its tip (tip last).

    The joints of a finger are the revolute frames whose names start with
    ``<finger>_``; for hand9's middle finger with the default fraction these are
    the midpoints of the three phalanges (Appendix B's A, B, C at r = L/2) and
    the tip.

    Examples
    --------
    >>> import limbsim
    >>> [p.name for p in finger_points(limbsim.load("hand9"), "middle")]
    ['middle_mcp@0.0285', 'middle_pip@0.0195', 'middle_dip@0.0135', 'middle_tip']
    """
    joints = [f.name for f in robot.description.frames
              if f.name.startswith(f"{finger}_") and f.joint_type != "fixed"]
    if not joints:
        raise ValueError(f"finger {finger!r} has no joints in robot {robot.name!r}")
    points = [phalanx_point(robot, j, float(fr) * _phalanx_length(robot, j)) for j in joints for fr in fractions]
    return points + [fingertip(robot, finger)]

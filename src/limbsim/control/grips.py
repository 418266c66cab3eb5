"""Grip primitives: named hand postures as joint set-points, for any intent source.

A grip is what a prosthesis user asks for (by myoelectric band, pattern
recognition, a switch) and what a position controller, or later the grasp
supervisor, executes. The set-points are for ``hand9`` (seed 000):

``open``
    All joints at zero, fingers extended: the rest and release posture.
``power``
    Seed 000 Table 2.1 (Cuadro 2.1): 86°, 74°, 57° for the three joints of every finger.
``tip_pinch``
    Index and thumb tips meet (fine tip, "punta fina" of the CDMIT hand, seed 001
    introduction); the middle finger stays extended.
``tripod``
    Middle, index and thumb tips close together (thick tip, "punta gruesa"); in
    hand9 the index sits 21 mm beside the middle finger (R5), so the thumb tip
    stops between them, about 10.5 mm from each.
``lateral``
    Key grip: middle finger curled as in the power grasp, index half flexed, the
    thumb tip on the middle of the index's middle phalanx.

The thesis prints only the power grasp. The other postures were found by
minimising the distance between the contact points over the joints within
hand9's limits (SciPy L-BFGS-B, 30 random starts) and rounded to 0.1°; the
tests check the contacts with the forward kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Grip", "GRIPS", "HAND9_JOINTS", "grip", "grip_setpoint"]

HAND9_JOINTS = ("middle_mcp", "middle_pip", "middle_dip", "index_mcp", "index_pip", "index_dip",
                "thumb_cmc", "thumb_mcp", "thumb_ip")


@dataclass(frozen=True)
class Grip:
    """A named posture of hand9.

    Attributes
    ----------
    name : str
    description : str
    degrees : tuple of 9 floats
        Set-points in :data:`HAND9_JOINTS` order [deg].
    contacts : tuple of (str, str)
        Pairs of hand9 frames (or ``"index_mid"``, the middle of the index's
        middle phalanx) that the posture brings together.
    source : str
    """

    name: str
    description: str
    degrees: tuple[float, ...]
    contacts: tuple[tuple[str, str], ...] = ()
    source: str = ""

    @property
    def q(self) -> np.ndarray:
        """Set-points [rad], (9,) in :data:`HAND9_JOINTS` order."""
        return np.radians(self.degrees)


GRIPS: dict[str, Grip] = {g.name: g for g in (
    Grip("open", "fingers extended (rest, release)", (0.0,) * 9, source="hand9 q = 0"),
    Grip("power", "power grasp, every finger at 86°, 74°, 57°", (86.0, 74.0, 57.0) * 3,
         source="seed 000 Table 2.1"),
    Grip("tip_pinch", "index and thumb tips meet", (0.0, 0.0, 0.0, 60.7, 54.1, 20.9, 57.4, -9.8, -2.4),
         contacts=(("index_tip", "thumb_tip"),), source="contact optimisation, module docstring"),
    Grip("tripod", "middle, index and thumb tips close together",
         (60.7, 49.6, 41.7, 67.2, 40.5, 30.3, 62.1, -12.2, -5.9),
         contacts=(("index_tip", "thumb_tip"), ("middle_tip", "thumb_tip")),
         source="contact optimisation, module docstring"),
    Grip("lateral", "key grip: thumb tip on the side of the index's middle phalanx",
         (86.0, 74.0, 57.0, 60.0, 40.0, 20.0, 37.2, -41.2, 25.7),
         contacts=(("thumb_tip", "index_mid"),), source="contact optimisation, module docstring"),
)}


def grip(name: str) -> Grip:
    """The grip called `name`; ValueError listing the known grips otherwise.

    Examples
    --------
    >>> grip("power").degrees[:3]
    (86.0, 74.0, 57.0)
    """
    try:
        return GRIPS[name]
    except KeyError:
        raise ValueError(f"unknown grip {name!r}; grips are {', '.join(GRIPS)}") from None


def grip_setpoint(name: str, joint_names) -> np.ndarray:
    """Set-points of a grip ordered as `joint_names` (a robot's), [rad].

    Raises
    ------
    ValueError
        If the grip is unknown or `joint_names` are not hand9's joints.

    Examples
    --------
    >>> import limbsim
    >>> hand = limbsim.load("hand9")
    >>> np.degrees(grip_setpoint("power", hand.joint_names))[:3].round(6).tolist()
    [86.0, 74.0, 57.0]
    """
    g = grip(name)
    names = list(joint_names)
    if sorted(names) != sorted(HAND9_JOINTS):
        raise ValueError(f"joint_names must be hand9's joints {HAND9_JOINTS}, got {names}")
    by_joint = dict(zip(HAND9_JOINTS, g.q))
    return np.array([by_joint[j] for j in names])

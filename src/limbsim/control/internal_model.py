"""Controller models that differ from the plant: scaled inertial parameters, no friction.

Computed torque needs the robot's dynamic parameters; in practice they are
known only approximately (seed 000 §2.1: "exige ... el conocimiento de los
valores numéricos de parámetros inerciales y de frotamiento"). A perturbed model
is built from the plant's description with :func:`dataclasses.replace`, so
every other field (geometry, limits) stays the plant's.
"""

from __future__ import annotations

import dataclasses

from ..robot import Robot

__all__ = ["perturbed_model"]


def perturbed_model(robot: Robot, inertia_scale: float = 1.0, friction: bool = True) -> Robot:
    """A copy of `robot` with its inertial parameters scaled, optionally without friction.

    Parameters
    ----------
    robot : Robot
        The plant.
    inertia_scale : float
        Factor > 0 applied to every link's mass and inertia tensor (so to its
        first moment m·c as well, the centre of mass being kept) and to every
        rotor inertia: 1.2 models parameters over-estimated by 20 %.
    friction : bool
        False drops viscous and Coulomb friction from the model.

    Returns
    -------
    Robot
        A new Robot (its own Pinocchio model and data), named ``<name>_model``.

    Raises
    ------
    ValueError
        If `inertia_scale` is not positive and finite.

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> hand = limbsim.load("hand9")
    >>> heavy = perturbed_model(hand, inertia_scale=1.2)
    >>> q = hand.q_zero + 0.3
    >>> bool(np.allclose(heavy.mass_matrix(q), 1.2 * hand.mass_matrix(q)))
    True
    """
    scale = float(inertia_scale)
    if not (scale > 0 and scale < float("inf")):
        raise ValueError(f"inertia_scale must be positive and finite, got {inertia_scale}")
    frames = []
    for f in robot.description.frames:
        changes = {"mass": f.mass * scale, "inertia": tuple(scale * v for v in f.inertia)}
        if f.is_joint:
            changes["rotor_inertia"] = f.rotor_inertia * scale
            if not friction:
                changes.update(viscous=0.0, coulomb=0.0)
        frames.append(dataclasses.replace(f, **changes))
    description = dataclasses.replace(robot.description, name=f"{robot.name}_model", frames=tuple(frames))
    return Robot(description)

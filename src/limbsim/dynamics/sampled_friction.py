"""Joint friction that a sampled controller cannot compensate, and descriptions without it.

A computed-torque loop sampled at period T compensates Coulomb friction with ``F̂c σ`` held
over the period. When the joint's motion changes direction inside it (stick/slip), up to F̂c
stays uncompensated (or is doubled) for T, which moves joint j by

``δ_j = ½ F̂c_j T² (A⁻¹)_jj``  [rad or m]

(A the mass matrix). Beyond a tracking tolerance that kick dominates the error; at δ ≈ 1 rad
the compensation itself drives the loop unstable (measured on an imported hand whose URDF
carries simulator-tuned friction, 5–12 N·m on links of 1e-5 kg·m²: diverged at every rate
tried from 1 to 20 kHz with the compensation, ran without it).
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["coulomb_kick", "without_friction"]


def coulomb_kick(robot, q, period: float) -> np.ndarray:
    """``½ F̂c T² (A⁻¹)_jj`` per joint at `q` for control period `period` [s] (module docstring); (n,) [rad or m].

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> float(coulomb_kick(limbsim.load("hand9"), np.zeros(9), 1e-3).max())   # no Coulomb friction
    0.0
    """
    return 0.5 * robot.coulomb * period**2 * np.diag(np.linalg.inv(robot.mass_matrix(q)))


def without_friction(description, joints, coulomb_only: bool = False):
    """The description with the friction of `joints` (names) set to 0: Coulomb only, or viscous too.

    Examples
    --------
    >>> import limbsim
    >>> from limbsim.models.description import parse_description
    >>> text = ('[robot]\\nname = "wheel"\\nangle_unit = "rad"\\n[[frame]]\\nname = "axle"\\nantecedent = "base"\\n'
    ...         'type = "revolute"\\nlimits = [-9, 9]\\nmass = 0.3\\ninertia = [1e-3, 1e-3, 2e-3, 0, 0, 0]\\ncoulomb = 5.0\\n'
    ...         'viscous = 1.0\\n')
    >>> f = without_friction(parse_description(text), ["axle"], coulomb_only=True).frame("axle")
    >>> f.coulomb, f.viscous
    (0.0, 1.0)
    """
    names = set(joints)
    zero = dict(coulomb=0.0) if coulomb_only else dict(coulomb=0.0, viscous=0.0)
    frames = tuple(dataclasses.replace(f, **zero) if f.name in names else f for f in description.frames)
    return dataclasses.replace(description, frames=frames)

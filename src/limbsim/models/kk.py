"""The Khalil–Kleinfinger frame transform (seed 000 eqs 1.5–1.6)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["kk_transform", "kk_placement"]


def kk_transform(gamma: float, b: float, alpha: float, d: float, theta: float, r: float) -> np.ndarray:
    """Homogeneous transform Rot(z,γ)·Trans(z,b)·Rot(x,α)·Trans(x,d)·Rot(z,θ)·Trans(z,r).

    Parameters
    ----------
    gamma, alpha, theta : float
        Angles [rad].
    b, d, r : float
        Distances [m].

    Returns
    -------
    (4, 4) ndarray
        Seed 000 eq 1.6, written out.

    Examples
    --------
    >>> import numpy as np
    >>> kk_transform(0, 0, 0, 0.057, np.pi / 2, 0).round(3)[:3, 3]
    array([0.057, 0.   , 0.   ])
    """
    cg, sg = np.cos(gamma), np.sin(gamma)
    ca, sa = np.cos(alpha), np.sin(alpha)
    ct, st = np.cos(theta), np.sin(theta)
    return np.array([
        [cg * ct - sg * ca * st, -cg * st - sg * ca * ct, sg * sa, d * cg + r * sg * sa],
        [sg * ct + cg * ca * st, -sg * st + cg * ca * ct, -cg * sa, d * sg - r * cg * sa],
        [sa * st, sa * ct, ca, r * ca + b],
        [0.0, 0.0, 0.0, 1.0],
    ])


def kk_placement(gamma: float, b: float, alpha: float, d: float, theta: float, r: float) -> pin.SE3:
    """The same transform as a Pinocchio ``SE3``."""
    T = kk_transform(gamma, b, alpha, d, theta, r)
    return pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())

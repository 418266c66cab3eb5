"""Mass properties from geometry: primitive solids, the parallel-axis theorem, composite bodies.

The thesis computes link and actuator inertias in CAD (seed 002 §2.7): the
moment about a motor axis is the centroidal moment plus ``M d²`` (eq 2.3, and
per axis eqs 2.7–2.9), and the inertia of a chain of pieces about one axis is the
sum of the pieces' inertias about that axis. :class:`MassProperties` does the
same arithmetic on full tensors, so a user can build a link's ``mass``, ``com``
and ``inertia`` fields from simple solids.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_array

__all__ = ["MassProperties", "solid_cylinder", "solid_box", "solid_sphere", "parallel_axis"]


def parallel_axis(inertia_com, mass: float, offset) -> np.ndarray:
    """Inertia tensor about a point displaced by `offset` from the centre of mass.

    ``I_o = I_c + m (|d|² E₃ − d dᵀ)`` (Steiner); its diagonal is seed 002
    eqs 2.7–2.9, e.g. ``I_x = I_cx' + m (ȳ² + z̄²)``.

    Parameters
    ----------
    inertia_com : (3, 3) array_like
        Tensor about the centre of mass [kg·m²].
    mass : float
        [kg] ≥ 0.
    offset : (3,) array_like
        Vector from the new point to the centre of mass [m].

    Returns
    -------
    (3, 3) ndarray

    Examples
    --------
    >>> I = parallel_axis(np.zeros((3, 3)), 2.0, [0.0, 0.5, 0.0])   # point mass 0.5 m off along y
    >>> np.diag(I).tolist()
    [0.5, 0.0, 0.5]
    """
    # Written so that NaN fails too (NaN < 0 is False).
    if not (mass >= 0):
        raise ValueError(f"mass must be >= 0, got {mass}")
    # A (3,) or scalar inertia_com would broadcast against the (3, 3) Steiner term without an error.
    I_c = as_array(inertia_com, (3, 3), "inertia_com")
    d = as_array(offset, (3,), "offset")
    return I_c + mass * (d @ d * np.eye(3) - np.outer(d, d))


@dataclass(frozen=True)
class MassProperties:
    """Mass, centre of mass and centroidal inertia tensor of a rigid body, in one frame.

    Attributes
    ----------
    mass : float
        [kg].
    com : (3,) ndarray
        Centre of mass [m].
    inertia : (3, 3) ndarray
        Tensor about the centre of mass, same axes [kg·m²].

    Examples
    --------
    Two 1 kg point masses 0.2 m apart have I = 2 · 1 · 0.1² about their midpoint:

    >>> a = MassProperties(1.0, [0.0, 0.0, 0.0], np.zeros((3, 3)))
    >>> pair = a + a.translated([0.2, 0.0, 0.0])
    >>> pair.com.tolist(), round(float(pair.inertia[1, 1]), 12)
    ([0.1, 0.0, 0.0], 0.02)
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "com", as_array(self.com, (3,), "com"))
        object.__setattr__(self, "inertia", as_array(self.inertia, (3, 3), "inertia"))
        if not self.mass >= 0:
            raise ValueError(f"mass must be >= 0, got {self.mass}")

    def about(self, point) -> np.ndarray:
        """Inertia tensor about `point` (parallel axes) [kg·m²]."""
        return parallel_axis(self.inertia, self.mass, self.com - np.asarray(point, float))

    def moment_about_axis(self, point, axis) -> float:
        """Moment of inertia about the line through `point` along `axis` (seed 002 eq 2.3) [kg·m²]."""
        u = np.asarray(axis, float)
        u = u / np.linalg.norm(u)
        return float(u @ self.about(point) @ u)

    def translated(self, offset) -> "MassProperties":
        """The same body moved by `offset` [m]."""
        return MassProperties(self.mass, self.com + np.asarray(offset, float), self.inertia)

    def rotated(self, rotation) -> "MassProperties":
        """The same body rotated by `rotation` (3, 3) about the frame origin."""
        R = np.asarray(rotation, float)
        return MassProperties(self.mass, R @ self.com, R @ self.inertia @ R.T)

    def __add__(self, other: "MassProperties") -> "MassProperties":
        """The composite body (seed 002 §2.7: masses and moments add about a common point)."""
        mass = self.mass + other.mass
        if mass == 0:
            return MassProperties(0.0, np.zeros(3), np.zeros((3, 3)))
        com = (self.mass * self.com + other.mass * other.com) / mass
        return MassProperties(mass, com, self.about(com) + other.about(com))

    def description_fields(self) -> dict:
        """``mass``, ``com`` and ``inertia`` (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) as in a TOML frame."""
        I = self.inertia
        return {"mass": float(self.mass), "com": [float(c) for c in self.com],
                "inertia": [float(I[0, 0]), float(I[1, 1]), float(I[2, 2]), float(I[0, 1]), float(I[0, 2]),
                            float(I[1, 2])]}


def _positive(**values: float) -> None:
    for name, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive and finite, got {value}")


def solid_cylinder(density: float, radius: float, length: float, axis: int = 0, start: float = 0.0) -> MassProperties:
    """A uniform solid cylinder along coordinate `axis` from `start` to `start + length`.

    ``m = ρ π r² L``, ``I_axis = m r² / 2``, ``I_⊥ = m (3 r² + L²) / 12`` about the centre.

    Examples
    --------
    >>> c = solid_cylinder(1220.0, 0.005, 0.04)   # a nylon phalanx along x
    >>> round(c.mass, 6), c.com.tolist()
    (0.003833, [0.02, 0.0, 0.0])
    """
    _positive(density=density, radius=radius, length=length)
    if axis not in (0, 1, 2):
        raise ValueError(f"axis must be 0, 1 or 2 (x, y, z), got {axis!r}")
    mass = density * np.pi * radius**2 * length
    perp = mass * (3 * radius**2 + length**2) / 12
    diag = np.full(3, perp)
    diag[axis] = mass * radius**2 / 2
    com = np.zeros(3)
    com[axis] = start + length / 2
    return MassProperties(mass, com, np.diag(diag))


def solid_box(density: float, size, center=(0.0, 0.0, 0.0)) -> MassProperties:
    """A uniform box of edge lengths ``size = (a, b, c)`` along x, y, z [m]; ``I_xx = m (b² + c²) / 12``."""
    a, b, c = (float(s) for s in size)
    _positive(density=density, a=a, b=b, c=c)
    mass = density * a * b * c
    return MassProperties(mass, center, np.diag([mass * (b * b + c * c), mass * (a * a + c * c),
                                                 mass * (a * a + b * b)]) / 12)


def solid_sphere(density: float, radius: float, center=(0.0, 0.0, 0.0)) -> MassProperties:
    """A uniform sphere; ``I = 2 m r² / 5`` on every axis."""
    _positive(density=density, radius=radius)
    mass = density * 4 / 3 * np.pi * radius**3
    return MassProperties(mass, center, np.eye(3) * 0.4 * mass * radius**2)

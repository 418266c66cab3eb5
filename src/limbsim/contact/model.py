"""A compliant contact law between robot points and fixed surfaces.

Normal force (penetration δ = −gap ≥ 0, its rate δ̇ = −v·n)::

    f_n = max(0, k δ + c δ̇)

a Kelvin–Voigt spring–damper that never pulls: when the damper would pull the
surfaces together (fast separation) the force is zero. Tangential force,
regularised Coulomb friction (stick–slip)::

    f_t = −min(c_t, μ f_n / |v_t|) · v_t

below the slip speed ``μ f_n / c_t`` a viscous "stick" law (|f_t| < μ f_n), above it
Coulomb sliding (|f_t| = μ f_n). The stick slope c_t is bounded on purpose: the
usual regularisation ``μ f_n / v_s`` with a small v_s gives, on hand9's gram-scale
distal phalanges, a damping rate c/m of 10⁶/s that explicit integrators (RK4 at
0.1–0.25 ms) cannot follow — the tips chatter. Static friction that truly
sticks needs an implicit contact solver (the MuJoCo backend). Both laws are memoryless and
dissipative: with the contact potential ``½ k δ²`` the power of the contact
forces on the robot is ``−c δ̇² − |f_t|·|v_t| ≤ 0`` while the spring–damper
pushes, and ``k δ δ̇ < 0`` while it is cut off (δ > 0, δ̇ < 0), so the total
energy of a robot bouncing on a surface never increases (tested).

Default constants
-----------------
``stiffness = 5000 N/m``: the order of a human or silicone-padded fingertip at
1–10 N (a 1–2 mm pad compression; Pawluk & Howe 1999 report 2–8 N/mm for human
finger pads at a few newtons, prosthetic silicone pads are softer). It keeps the
contact's natural frequency with hand9's gram-scale phalanges (≈ 1–2 kHz) within
reach of the simulator's 0.25 ms RK4 step.
``damping = 5 N·s/m``: about critical damping for a 5 g fingertip effective mass
on that spring (2√(k m) ≈ 10 N·s/m), so impacts do not ring.
``friction = 0.8``: silicone or skin on dry objects (0.5–1.2).
``stick_damping = 5 N·s/m``: c_t, the stick slope, like the normal damping.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pinocchio as pin

from .._checks import as_array, checked_vector
from ..dynamics.rigid_body import PointForce
from .points import ContactPoint
from .reading import ForceReading
from .surfaces import Surface

__all__ = ["ContactModel", "ContactState"]


@dataclass(frozen=True)
class ContactState:
    """One point touching one surface.

    Attributes
    ----------
    point : ContactPoint
    surface : int
        Index of the surface in :attr:`ContactModel.surfaces`.
    position, velocity : (3,) ndarray
        World position [m] and velocity [m/s] of the point.
    normal : (3,) ndarray
        Outward unit normal of the surface.
    penetration : float
        δ = −gap ≥ 0 [m].
    normal_force : float
        f_n ≥ 0 [N].
    tangential_force : (3,) ndarray
        Friction on the robot [N].
    """

    point: ContactPoint
    surface: int
    position: np.ndarray
    velocity: np.ndarray
    normal: np.ndarray
    penetration: float
    normal_force: float
    tangential_force: np.ndarray

    @property
    def force_on_robot(self) -> np.ndarray:
        """Total contact force on the robot, world axes (3,) [N]."""
        return self.normal_force * self.normal + self.tangential_force


class ContactModel:
    """Contact between points of a robot and fixed surfaces (module docstring for the laws).

    Parameters
    ----------
    robot : Robot
        The plant. Its Pinocchio data is used as scratch space.
    points : sequence of ContactPoint
        Points that may touch (fingertips, phalanx points), unique names.
    surfaces : sequence of Surface
    stiffness : float
        k [N/m] > 0.
    damping : float
        c [N·s/m] ≥ 0.
    friction : float
        Coulomb coefficient μ ≥ 0.
    stick_damping : float
        Stick slope c_t [N·s/m] > 0 of the regularised friction.

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> from limbsim.contact import Plane, fingertip
    >>> hand = limbsim.load("hand9")
    >>> tip = fingertip(hand, "middle")            # at z = 0.123 m for q = 0
    >>> contact = ContactModel(hand, [tip], [Plane(point=(0, 0, 0.122), normal=(0, 0, -1))])
    >>> [round(float(f), 6) for f in contact.point_forces(hand.q_zero, hand.q_zero)[0].force]
    [0.0, 0.0, -5.0]
    """

    def __init__(self, robot, points: Sequence[ContactPoint], surfaces: Sequence[Surface], *,
                 stiffness: float = 5000.0, damping: float = 5.0, friction: float = 0.8,
                 stick_damping: float = 5.0):
        self.robot = robot
        self.points = list(points)
        self.surfaces = list(surfaces)
        for k, p in enumerate(self.points):
            if not isinstance(p, ContactPoint):
                raise ValueError(f"points[{k}] must be a ContactPoint, got {type(p).__name__}")
        names = [p.name for p in self.points]
        if len(set(names)) != len(names):
            raise ValueError(f"points must have unique names, got {names}")
        for k, s in enumerate(self.surfaces):
            if not isinstance(s, Surface):
                raise ValueError(f"surfaces[{k}] must be a Surface, got {type(s).__name__}")
        if not (np.isfinite(stiffness) and stiffness > 0):
            raise ValueError(f"stiffness must be > 0, got {stiffness}")
        if not (np.isfinite(damping) and damping >= 0):
            raise ValueError(f"damping must be >= 0, got {damping}")
        if not (np.isfinite(friction) and friction >= 0):
            raise ValueError(f"friction must be >= 0, got {friction}")
        if not (np.isfinite(stick_damping) and stick_damping > 0):
            raise ValueError(f"stick_damping must be > 0, got {stick_damping}")
        self.stiffness, self.damping = float(stiffness), float(damping)
        self.friction, self.stick_damping = float(friction), float(stick_damping)
        self._fids = [robot.frame_id(p.frame) for p in self.points]
        self._local = [as_array(p.point, (3,), f"points[{k}].point") for k, p in enumerate(self.points)]
        self._index = {name: k for k, name in enumerate(names)}

    def _positions(self, q) -> np.ndarray:
        model, data = self.robot.model, self.robot.data
        pin.framesForwardKinematics(model, data, q)
        return np.array([data.oMf[fid].act(local) for fid, local in zip(self._fids, self._local)])

    def _velocity(self, k: int, position: np.ndarray) -> np.ndarray:
        """World velocity of point k (after forwardKinematics with q̇)."""
        twist = pin.getFrameVelocity(self.robot.model, self.robot.data, self._fids[k],
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        w, r = twist.angular, position - self.robot.data.oMf[self._fids[k]].translation
        # ω × r written out: np.cross costs more than the kinematics here.
        return twist.linear + np.array([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]])

    def states(self, q, qd) -> list[ContactState]:
        """Every (point, surface) pair in contact at state (q, q̇), with its forces."""
        q, qd = checked_vector(q, self.robot.n, "q"), checked_vector(qd, self.robot.n, "qd")
        positions = self._positions(q)
        hits = []
        for s_index, surface in enumerate(self.surfaces):
            gaps, normals = surface.gaps_and_normals(positions)
            hits += [(k, s_index, float(gaps[k]), normals[k]) for k in np.flatnonzero(gaps < 0)]
        if not hits:
            return []
        pin.forwardKinematics(self.robot.model, self.robot.data, q, qd)
        k_n, c, mu, ct = self.stiffness, self.damping, self.friction, self.stick_damping
        out = []
        for k, s_index, gap, n in hits:
            p = positions[k]
            v = self._velocity(k, p)
            vn = float(v @ n)
            fn = max(0.0, -k_n * gap - c * vn)
            vt = v - vn * n
            speed = float(np.sqrt(vt @ vt))
            ft = -min(ct, mu * fn / speed) * vt if speed > 0 else np.zeros(3)
            out.append(ContactState(self.points[k], s_index, p.copy(), v, np.array(n), -gap, fn, ft))
        return out

    def point_forces(self, q, qd) -> list[PointForce]:
        """The contact forces on the robot as PointForce (for inverse/forward dynamics)."""
        return [PointForce(s.point.frame, s.force_on_robot, s.point.point) for s in self.states(q, qd)]

    def __call__(self, t: float, q, qd) -> list[PointForce]:
        """``external_forces`` hook of :func:`limbsim.sim.simulate` (time-invariant)."""
        return self.point_forces(q, qd)

    def potential_energy(self, q) -> float:
        """Energy stored in the contact springs, ``Σ ½ k δ²`` [J]."""
        q = checked_vector(q, self.robot.n, "q")
        return sum(0.5 * self.stiffness * s.penetration ** 2 for s in self.states(q, np.zeros_like(q)))

    def reading(self, q, qd, names: Sequence[str]) -> ForceReading:
        """What force sensors at the points `names` report (forces the robot exerts).

        Raises
        ------
        ValueError
            If a name is not one of the model's points.
        """
        rows = self._rows(names)
        force, normal = np.zeros((len(rows), 3)), np.zeros((len(rows), 3))
        touching = np.zeros(len(rows), bool)
        where = {k: i for i, k in enumerate(rows)}
        for s in self.states(q, qd):
            i = where.get(self._index[s.point.name])
            if i is None:
                continue
            force[i] -= s.force_on_robot
            normal[i] = s.normal
            touching[i] = True
        return ForceReading(force, normal, touching)

    def sensor(self, names: Sequence[str]):
        """A sensor callable ``(t, q, qd) -> ForceReading`` for force controllers and the supervisor."""
        names = list(names)
        self._rows(names)
        return lambda t, q, qd: self.reading(q, qd, names)

    def _rows(self, names: Sequence[str]) -> list[int]:
        """Indices of the points `names`; ValueError naming the known points otherwise."""
        rows = []
        for name in names:
            if name not in self._index:
                raise ValueError(f"unknown contact point {name!r}; points are {list(self._index)}")
            rows.append(self._index[name])
        return rows

"""A compliant contact law between robot points and fixed surfaces.

Normal force (penetration δ = −gap ≥ 0, its rate δ̇ = −v·n)::

    f_n = max(0, k δ + c δ̇)

a Kelvin–Voigt spring–damper that never pulls: when the damper would pull the
surfaces together (fast separation) the force is zero. Tangential force,
regularised Coulomb friction (stick–slip)::

    f_t = −μ f_n · v_t / max(|v_t|, v_s)

below the slip speed v_s it is a steep viscous "stick" law (|f_t| < μ f_n),
above it Coulomb sliding (|f_t| = μ f_n). Both laws are memoryless and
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
``slip_velocity = 1 mm/s``: the width of the regularised stick zone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pinocchio as pin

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
    slip_velocity : float
        Regularisation speed v_s [m/s] > 0.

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
                 slip_velocity: float = 1e-3):
        self.robot = robot
        self.points = list(points)
        self.surfaces = list(surfaces)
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
        if not (np.isfinite(slip_velocity) and slip_velocity > 0):
            raise ValueError(f"slip_velocity must be > 0, got {slip_velocity}")
        self.stiffness, self.damping = float(stiffness), float(damping)
        self.friction, self.slip_velocity = float(friction), float(slip_velocity)
        self._fids = [robot.frame_id(p.frame) for p in self.points]
        self._local = [np.asarray(p.point, float) for p in self.points]
        self._index = {name: k for k, name in enumerate(names)}

    def _kinematics(self, q, qd):
        model, data = self.robot.model, self.robot.data
        pin.forwardKinematics(model, data, q, qd)
        pin.updateFramePlacements(model, data)
        for fid, local in zip(self._fids, self._local):
            placement = data.oMf[fid]
            offset = placement.rotation @ local
            twist = pin.getFrameVelocity(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            w = twist.angular
            # ω × r written out: np.cross costs more than the whole kinematics pass here.
            spin = np.array([w[1] * offset[2] - w[2] * offset[1], w[2] * offset[0] - w[0] * offset[2],
                             w[0] * offset[1] - w[1] * offset[0]])
            yield placement.translation + offset, twist.linear + spin

    def states(self, q, qd) -> list[ContactState]:
        """Every (point, surface) pair in contact at state (q, q̇), with its forces."""
        q, qd = self.robot._vector(q, "q"), self.robot._vector(qd, "qd")
        out = []
        k, c, mu, vs = self.stiffness, self.damping, self.friction, self.slip_velocity
        for point, (p, v) in zip(self.points, self._kinematics(q, qd)):
            for s_index, surface in enumerate(self.surfaces):
                gap, n = surface.gap_and_normal(p)
                if gap >= 0:
                    continue
                vn = float(v @ n)
                fn = max(0.0, -k * gap - c * vn)
                vt = v - vn * n
                ft = -mu * fn * vt / max(float(np.linalg.norm(vt)), vs)
                out.append(ContactState(point, s_index, p.copy(), v.copy(), n, -gap, fn, ft))
        return out

    def point_forces(self, q, qd) -> list[PointForce]:
        """The contact forces on the robot as PointForce (for inverse/forward dynamics)."""
        return [PointForce(s.point.frame, s.force_on_robot, s.point.point) for s in self.states(q, qd)]

    def __call__(self, t: float, q, qd) -> list[PointForce]:
        """``external_forces`` hook of :func:`limbsim.sim.simulate` (time-invariant)."""
        return self.point_forces(q, qd)

    def potential_energy(self, q) -> float:
        """Energy stored in the contact springs, ``Σ ½ k δ²`` [J]."""
        q = self.robot._vector(q, "q")
        return sum(0.5 * self.stiffness * s.penetration ** 2 for s in self.states(q, np.zeros_like(q)))

    def reading(self, q, qd, names: Sequence[str]) -> ForceReading:
        """What force sensors at the points `names` report (forces the robot exerts).

        Raises
        ------
        ValueError
            If a name is not one of the model's points.
        """
        rows = []
        for name in names:
            if name not in self._index:
                raise ValueError(f"unknown contact point {name!r}; points are {list(self._index)}")
            rows.append(self._index[name])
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
        for name in names:
            if name not in self._index:
                raise ValueError(f"unknown contact point {name!r}; points are {list(self._index)}")
        return lambda t, q, qd: self.reading(q, qd, names)

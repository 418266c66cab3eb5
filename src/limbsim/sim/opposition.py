"""Opposition grips planned by inverse kinematics on contact points: two fingertips on antipodal points of an object.

A hand whose derived grips close into a fist beside an object (the fingers' flexion is not
opposed by the thumb's) still holds it between two fingertips if their tips meet the object on
opposite sides of it. :func:`opposition_grips` finds such postures for any hand with a
``[hand]`` section, from kinematics alone, for a round object (a cylinder around a given axis,
or a sphere) of radius r:

- for a pair of fingers (A, B) the unknowns are their joints q, the object's centre c and a
  direction d ⟂ the cylinder's axis (any for a sphere); the tips' capsule centres must reach
  ``c + ρ_A d`` and ``c − ρ_B d`` (ρ = r + the capsule's radius), so that both contact normals
  lie on one line through the object's axis, ±d: the normal forces cancel and friction alone
  carries the weight, without a pivot torque (Murray, Li & Sastry 1994 §5.4: two soft-finger
  contacts with opposed normals are force closure for any μ > 0);
- each tip's distal link must point into the object (its direction t with ``t · (∓d) ≥``
  :data:`FACING`), so that the rounded tip, not the side of the phalanx, makes the contact;
- the hand closes onto the contact along the contact normals: a pre-shape posture has the tips
  :data:`GAP` out along ±d (a second least-squares solve, from the contact posture), and the grip
  posture continues the line from the pre-shape through the contact posture, which it reaches at
  :data:`CLOSE_AT` of the way (clipped to the joint ranges), so the fingers can squeeze past the
  touch. (Closing along the line from the open posture instead, a thumb whose first joint turns it
  into opposition sweeps its tip tangentially across the surface, meets it sliding and bounces off.)

It is a damped least-squares problem (scipy's trust-region reflective method within the
joint bounds), solved from a few starting postures along each finger's closing motion; the
solutions come back best first (smallest residual, then the farthest from the joint limits).
Whether a solution can be reached (the rest of the hand clears the object, nothing touches
first) is the scene's check (:mod:`limbsim.sim.grasp_scene`).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np
from scipy.optimize import least_squares

from ..models.hand import Grip

__all__ = ["Opposition", "opposition_grips", "CLOSE_AT", "FACING"]

#: Fraction of the closing motion (pre-shape to grip posture) at which the tips touch.
CLOSE_AT = 0.6
#: Fraction of each joint's range the contact posture keeps from its limits.
MARGIN = 0.05
#: Distance of the pre-shape's tips from their contact points, along the contact normals [m].
GAP = 0.01
#: Least cosine between a tip's distal link and the inward contact normal (45°).
FACING = 0.7
#: Residual [m] under which the tips count as on their contact points.
TOLERANCE = 5e-4


@dataclass(frozen=True)
class Opposition:
    """A two-tip opposition grasp of a round object.

    Attributes
    ----------
    grip : Grip
        The grip (name ``"opposition"``): the two fingers' joints at the grip posture, which
        reaches past the contact posture; the other fingers stay open.
    q_pre : (n,) ndarray
        The pre-shape: the tips :data:`GAP` short of their contact points.
    centre : (3,) ndarray
        The object's centre in the hand's world frame [m].
    normal : (3,) ndarray
        Unit d: finger A pushes the object along −d, finger B along +d.
    q_contact : (n,) ndarray
        The posture at which both tips touch.
    residual : float
        Norm of the contact-point error [m].
    """

    grip: Grip
    q_pre: np.ndarray
    centre: np.ndarray
    normal: np.ndarray
    q_contact: np.ndarray
    residual: float


def opposition_grips(robot, hand, q_open, size: float, tip_radius, axis=None, pairs=None,
                     starts: int = 4) -> list[Opposition]:
    """Postures where two fingertips hold a round object at antipodal points (module docstring), best first.

    Parameters
    ----------
    robot : Robot
    hand : Hand
    q_open : (n,) array_like
        The open posture (within the joint ranges).
    size : float
        The object's radius [m].
    tip_radius : callable finger name -> float
        Radius of the finger's distal collision capsule [m].
    axis : (3,) array_like, optional
        The cylinder's axis in the hand's world frame; None: a sphere.
    pairs : iterable of (str, str), optional
        Finger pairs to try; default every pair of the hand's fingers.
    starts : int
        Starting postures per pair.

    Returns
    -------
    list of Opposition
        Solutions whose residual is below :data:`TOLERANCE`, best first (possibly empty).

    Examples
    --------
    A shipped hand pinches a 20 mm ball between two fingertips (capsules of 5 mm radius): the tips lie
    on one line through the ball's centre, 2 (10 + 5) mm apart:

    >>> import numpy as np, limbsim
    >>> from limbsim.models.hand import hand_of
    >>> robot = limbsim.load("hand9")
    >>> hand = hand_of(robot)
    >>> q_open = np.clip(robot.q_zero, robot.q_min, robot.q_max)
    >>> best = opposition_grips(robot, hand, q_open, 0.01, lambda finger: 0.005)[0]
    >>> a, b = (robot.frame_pose(best.q_contact, hand.finger(f).tip)[:3, 3] for f in best.grip.fingers)
    >>> round(float(np.linalg.norm(a - b)) * 1e3, 3), round(float((a - b) @ best.normal) * 1e3, 3)
    (30.0, 30.0)
    >>> bool(np.allclose((a + b) / 2, best.centre, atol=1e-6))
    True
    """
    q_open = np.asarray(q_open, float)
    names = list(robot.joint_names)
    margin = MARGIN * (robot.q_max - robot.q_min)    # room to squeeze past the contact
    lo, hi = robot.q_min + margin, robot.q_max - margin
    axis = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
    found = []
    for a, b in (pairs if pairs is not None else combinations(hand.finger_names, 2)):
        fa, fb = hand.finger(a), hand.finger(b)
        idx = [names.index(j) for j in (*fa.joints, *fb.joints) if j in names]
        rho = (size + tip_radius(a), size + tip_radius(b))
        problem = _PairProblem(robot, q_open, idx, (fa, fb), rho, axis)
        for s in np.linspace(0.3, 0.9, starts):
            x0 = problem.start(q_open + s * (np.clip(hi, lo, hi) - q_open) * (hi > q_open + 1e-9))
            lower = np.r_[lo[idx], np.full(x0.size - len(idx), -np.inf)]
            upper = np.r_[hi[idx], np.full(x0.size - len(idx), np.inf)]
            x0[:len(idx)] = np.clip(x0[:len(idx)], lower[:len(idx)] + 1e-9, upper[:len(idx)] - 1e-9)
            fit = least_squares(problem.residuals, x0, bounds=(lower, upper), x_scale="jac", max_nfev=400)
            error = float(np.linalg.norm(problem.contact_error(fit.x)))
            if error > TOLERANCE or not problem.facing(fit.x):
                continue
            q, centre, d = problem.unpack(fit.x)
            q_pre = problem.pre_shape(q, centre, d)
            if q_pre is None:
                continue
            # Room to squeeze: the least fraction of a joint's range left between it and its limit.
            span = np.maximum(robot.q_max - robot.q_min, 1e-9)[idx]
            room = float(np.min(np.minimum(q[idx] - robot.q_min[idx], robot.q_max[idx] - q[idx]) / span))
            grip_q = np.clip(q_pre + (q - q_pre) / CLOSE_AT, robot.q_min, robot.q_max)
            setpoint = tuple((names[i], float(grip_q[i])) for i in idx)
            grip = Grip("opposition", setpoint, (a, b), description=f"{a} and {b} tips on antipodal points "
                        f"of a {2e3 * size:g} mm object", source="planned")
            found.append((error > 1e-4, -room, Opposition(grip, q_pre, centre, d, q, error)))
    found.sort(key=lambda item: item[:2])
    return [item[2] for item in found]


class _PairProblem:
    """The least-squares problem of one finger pair: x = (q[idx], c (3), direction parameters)."""

    def __init__(self, robot, q_open, idx, fingers, rho, axis):
        self.robot, self.q_open, self.idx, self.fingers, self.rho, self.axis = robot, q_open, idx, fingers, rho, axis
        if axis is not None:   # d = cos φ e1 + sin φ e2 in the plane ⟂ axis
            e1 = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
            self.e1 = e1 / np.linalg.norm(e1)
            self.e2 = np.cross(axis, self.e1)

    def unpack(self, x):
        q = self.q_open.copy()
        q[self.idx] = x[:len(self.idx)]
        centre = x[len(self.idx):len(self.idx) + 3]
        p = x[len(self.idx) + 3:]
        if self.axis is not None:
            d = np.cos(p[0]) * self.e1 + np.sin(p[0]) * self.e2
        else:
            d = p / max(np.linalg.norm(p), 1e-12)
        return q, centre, d

    def tips(self, q):
        """Tip positions and distal-link directions of both fingers; (2, 3), (2, 3)."""
        points, directions = [], []
        for f in self.fingers:
            tip = self.robot.frame_pose(q, f.tip)[:3, 3]
            last = self.robot.frame_pose(q, f.joints[-1])[:3, 3]
            t = tip - last
            points.append(tip)
            directions.append(t / max(np.linalg.norm(t), 1e-12))
        return np.array(points), np.array(directions)

    def contact_error(self, x):
        q, centre, d = self.unpack(x)
        points, _ = self.tips(q)
        return np.r_[points[0] - (centre + self.rho[0] * d), points[1] - (centre - self.rho[1] * d)]

    def facing(self, x) -> bool:
        q, _, d = self.unpack(x)
        _, t = self.tips(q)
        return bool(t[0] @ -d >= FACING and t[1] @ d >= FACING)

    def residuals(self, x):
        q, centre, d = self.unpack(x)
        points, t = self.tips(q)
        contact = np.r_[points[0] - (centre + self.rho[0] * d), points[1] - (centre - self.rho[1] * d)]
        # Soft barrier: a tip that does not face the object costs as much as 10 mm of contact error per unit.
        facing = 0.01 * np.maximum(0.0, FACING + 0.05 - np.array([t[0] @ -d, t[1] @ d]))
        extra = [] if self.axis is not None else [0.01 * (np.linalg.norm(x[len(self.idx) + 3:]) - 1.0)]
        return np.r_[contact, facing, extra]

    def pre_shape(self, q, centre, d):
        """The posture nearest `q` with the tips :data:`GAP` out along the contact normals; None if out of reach."""
        rho = (self.rho[0] + GAP, self.rho[1] + GAP)

        def residuals(y):
            p = self.q_open.copy()
            p[self.idx] = y
            points, _ = self.tips(p)
            return np.r_[points[0] - (centre + rho[0] * d), points[1] - (centre - rho[1] * d), 1e-3 * (y - q[self.idx])]

        lower, upper = self.robot.q_min[self.idx], self.robot.q_max[self.idx]
        fit = least_squares(residuals, np.clip(q[self.idx], lower, upper), bounds=(lower, upper), max_nfev=200)
        if np.linalg.norm(fit.fun[:6]) > TOLERANCE:
            return None
        out = self.q_open.copy()
        out[self.idx] = fit.x
        return out

    def start(self, q):
        points, _ = self.tips(q)
        centre = points.mean(axis=0)
        gap = points[0] - points[1]
        if self.axis is not None:
            return np.r_[q[self.idx], centre, np.arctan2(gap @ self.e2, gap @ self.e1)]
        return np.r_[q[self.idx], centre, gap / max(np.linalg.norm(gap), 1e-9)]

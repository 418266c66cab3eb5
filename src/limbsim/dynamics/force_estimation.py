"""Force ↔ torque mapping at contact points: τ = Σ Jᵀ F and its damped inverse (seed 000 eqs 2.15–2.56, B.11).

Mapping. By virtual work (eqs 2.20–2.23) a force F exerted at a point whose
velocity is ``ṗ = J_p q̇`` costs the joint torque ``τ = J_pᵀ F``; for several
contacts on a finger, at its tip or anywhere along its phalanges (Appendix B),
the torques add: ``τ = J_Aᵀ F_A + J_Bᵀ F_B + J_Cᵀ F_C`` (eq B.11).
:func:`jacobian_transpose_torque` computes it from the robot's point Jacobians.

Estimation. The thesis inverts eq 2.36, ``F = inv(Jᵀ) τ`` (eq 2.46), notes that
for the planar middle and index fingers Jᵀ is not invertible (their tip cannot
push along the flexion axis x, eqs 2.47 and 2.50 set f_x = 0), and avoids the
singularities at the edge of the workspace by clamping joint angles. Here
``F̂ = (Jᵀ)⁺_λ τ`` is the damped least-squares (Levenberg–Marquardt) inverse
from the singular value decomposition ``Jᵀ = U Σ Vᵀ``::

    F̂ = Σ_i σ_i / (σ_i² + λ²) · v_i (u_iᵀ τ)

and :class:`ForceEstimate` says what the torques cannot tell:

- ``unobservable``: force directions v_i with σ_i ≈ 0 (the null space of Jᵀ:
  x for a planar finger, the finger's own axis when it is fully extended);
  their components are not estimated (set to 0);
- ``residual``: the part of τ outside the range of Jᵀ (a planar finger has
  three joint torques but only two force components: a torque pattern that no
  tip force produces, e.g. from a contact on another phalanx, shows up here);
- ``reliable``: False when an estimated direction is badly conditioned
  (σ_i < ``reliable_ratio`` · σ_max), where noise in τ is amplified by
  1/σ_i and the damping biases the estimate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .._checks import as_array, checked_vector
from .rigid_body import PointForce

__all__ = ["jacobian_transpose_torque", "stacked_jacobian", "ForceEstimate", "estimate_forces", "estimation_map",
           "jacobian_estimation_map", "finger_joints", "point_joints"]


def jacobian_transpose_torque(robot, q, forces: Sequence[PointForce]) -> np.ndarray:
    """``τ = Σ_k J_kᵀ F_k`` (eqs 2.23, B.11): the joint torque that exerts the forces F_k.

    Parameters
    ----------
    robot : Robot
    q : (n,) array_like
    forces : sequence of PointForce
        Each force exerted by the robot at a point of a frame, world axes [N].

    Returns
    -------
    (n,) ndarray
        Joint torques [N·m]. For forces acting *on* the robot, inverse dynamics
        adds ``−Σ J_kᵀ F_k`` (limbsim.dynamics.rigid_body).

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> hand = limbsim.load("hand9")
    >>> tau = jacobian_transpose_torque(hand, hand.q_zero, [PointForce("middle_tip", (0, -1.0, 0))])
    >>> tau[:3].round(6).tolist()      # 1 N along −y at the tip, fingers straight: lever arms 123, 66, 27 mm
    [0.123, 0.066, 0.027]
    """
    q = checked_vector(q, robot.n, "q")
    tau = np.zeros(robot.n)
    for k, pf in enumerate(forces):
        f = as_array(pf.force, (3,), f"forces[{k}].force")
        tau += robot.point_jacobian(q, pf.frame, pf.point).T @ f
    return tau


def finger_joints(robot, q, frame: str, point=(0.0, 0.0, 0.0), tol: float = 1e-12) -> np.ndarray:
    """Indices of the joints that move a point (the non-zero columns of its Jacobian); (m,) int."""
    return _moving_columns(robot.point_jacobian(checked_vector(q, robot.n, "q"), frame, point), tol)


def _moving_columns(J: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    return np.flatnonzero(np.linalg.norm(J, axis=0) > tol)


def point_joints(robot, frame: str, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The joints that move a point in general, whatever the posture.

    :func:`finger_joints` at the test pose ``q_zero + 0.3``: at q_zero a column can
    vanish by alignment (a straight finger's tip on an axis). The kinematic tree (the
    joints supporting the frame) is not the same answer: it also lists a joint whose
    axis passes through the point (a joint frame's own joint), whose column is zero.

    Parameters
    ----------
    robot : Robot
    frame : str
    point : (3,) array_like
        In the frame's axes [m].

    Returns
    -------
    (m,) ndarray of int
    """
    return finger_joints(robot, robot.q_zero + 0.3, frame, point)


def stacked_jacobian(robot, q, points: Sequence[tuple[str, Sequence[float]]], joints) -> np.ndarray:
    """``[J_1 ; … ; J_k]`` restricted to `joints`: (3k, m), so that ``τ_joints = Jᵀ [F_1; …; F_k]``."""
    q = checked_vector(q, robot.n, "q")
    return np.vstack([robot.point_jacobian(q, frame, point)[:, joints] for frame, point in points])


@dataclass(frozen=True)
class ForceEstimate:
    """Contact forces estimated from joint torques, with what could not be estimated.

    Attributes
    ----------
    force : (k, 3) ndarray
        F̂ at each contact point, world axes [N] (exerted by the robot).
    singular_values : (r,) ndarray
        Singular values of Jᵀ [m], decreasing.
    unobservable : (u, 3k) ndarray
        Unit force directions (stacked over the points) that produce no torque.
    residual : (m,) ndarray
        Part of τ outside the range of Jᵀ [N·m].
    reliable : bool
        False near a singularity (module docstring).
    """

    force: np.ndarray
    singular_values: np.ndarray
    unobservable: np.ndarray
    residual: np.ndarray
    reliable: bool

    @property
    def consistent(self) -> bool:
        """True when τ is (numerically) in the range of Jᵀ: some contact forces explain it exactly."""
        return bool(np.linalg.norm(self.residual) <= 1e-9 * max(1.0, float(np.abs(self.force).max(initial=0.0))))


def estimate_forces(robot, q, tau, points: Sequence[tuple[str, Sequence[float]]], joints=None, *,
                    damping: float = 1e-3, rank_tolerance: float = 1e-8,
                    reliable_ratio: float = 0.05) -> ForceEstimate:
    """Damped least-squares estimate ``F̂ = (Jᵀ)⁺_λ τ`` of contact forces (eqs 2.46–2.56, done robustly).

    Parameters
    ----------
    robot : Robot
    q : (n,) array_like
    tau : (n,) array_like
        Joint torques attributed to the contact forces [N·m] (gravity and
        dynamics already removed).
    points : sequence of (frame, point)
        The contact points whose forces are estimated.
    joints : (m,) array_like of int, optional
        Joints whose torques are used; default those that move the points.
    damping : float
        λ [m] ≥ 0 of the damped inverse.
    rank_tolerance : float
        σ_i ≤ rank_tolerance · max(σ_max, 1 m·1e-3) counts as zero (an unobservable direction).
    reliable_ratio : float
        A retained σ_i below this fraction of σ_max makes the estimate unreliable.

    Returns
    -------
    ForceEstimate

    Raises
    ------
    ValueError
        On a negative `damping` or a bad shape (naming the argument).

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> hand = limbsim.load("hand9")
    >>> q = np.radians([30, 40, 20, 0, 0, 0, 0, 0, 0])
    >>> tau = jacobian_transpose_torque(hand, q, [PointForce("middle_tip", (0.3, -1.0, 0.5))])
    >>> est = estimate_forces(hand, q, tau, [("middle_tip", (0, 0, 0))], damping=0.0)
    >>> est.force.round(6).tolist(), est.unobservable.round(6).tolist()   # f_x cannot be seen (eq 2.47)
    ([[0.0, -1.0, 0.5]], [[1.0, 0.0, 0.0]])
    """
    q = checked_vector(q, robot.n, "q")
    tau = checked_vector(tau, robot.n, "tau")
    if not (np.isfinite(damping) and damping >= 0):
        raise ValueError(f"damping must be >= 0, got {damping}")
    points = [(frame, as_array(point, (3,), f"points[{k}] point")) for k, (frame, point) in enumerate(points)]
    if not points:
        raise ValueError("points must name at least one contact point")
    if joints is None:
        joints = np.unique(np.concatenate([finger_joints(robot, q, f, p) for f, p in points]))
    joints = np.asarray(joints, int)
    U, s, Vt, rank = _svd_rank(stacked_jacobian(robot, q, points, joints).T, rank_tolerance)   # of Jᵀ: (m, 3k)
    t = tau[joints]
    coeff = U[:, :rank].T @ t
    gains = s[:rank] / (s[:rank] ** 2 + damping ** 2)
    force = Vt[:rank].T @ (gains * coeff)
    residual = t - U[:, :rank] @ coeff
    reliable = bool(rank > 0 and s[rank - 1] >= reliable_ratio * s[0])
    return ForceEstimate(force.reshape(len(points), 3), s, Vt[rank:], residual, reliable)


def estimation_map(robot, q, frame: str, point=(0.0, 0.0, 0.0), joints=None, damping: float = 1e-3,
                   rank_tolerance: float = 1e-8) -> np.ndarray:
    """The matrix M with ``F̂ = M F`` when τ = Jᵀ F is estimated back (one point); (3, 3).

    ``M = V diag(σ²/(σ²+λ²)) Vᵀ`` over the observable directions: the identity
    for an invertible, well-conditioned Jᵀ without damping, a projection that
    drops f_x for the planar fingers. An estimator that reads the torque it
    commands (seed 000 §2.2.3, Fig. 2.10) sees exactly ``M F``.

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> hand = limbsim.load("hand9")
    >>> M = estimation_map(hand, np.radians([30, 40, 20, 0, 0, 0, 0, 0, 0]), "middle_tip", damping=0.0)
    >>> np.diag(M).round(9).tolist()
    [0.0, 1.0, 1.0]
    """
    q = checked_vector(q, robot.n, "q")
    point = as_array(point, (3,), "point")
    J = robot.point_jacobian(q, frame, point)
    if joints is None:
        joints = _moving_columns(J)   # finger_joints without computing J a second time
    return jacobian_estimation_map(J[:, np.asarray(joints, int)], damping, rank_tolerance)


def jacobian_estimation_map(J: np.ndarray, damping: float = 1e-3, rank_tolerance: float = 1e-8) -> np.ndarray:
    """:func:`estimation_map` from a Jacobian already at hand (a force controller's, every tick).

    Parameters
    ----------
    J : (3, m) array_like
        The point Jacobian's columns of the joints whose torques are read.
    damping, rank_tolerance : float
        As in :func:`estimation_map`.

    Returns
    -------
    (3, 3) ndarray
    """
    _, s, Vt, rank = _svd_rank(np.asarray(J, float).T, rank_tolerance)
    V = Vt[:rank].T
    return V @ np.diag(s[:rank] ** 2 / (s[:rank] ** 2 + damping ** 2)) @ V.T


def _svd_rank(A: np.ndarray, rank_tolerance: float):
    """Full SVD ``A = U Σ Vᵀ`` of a Jᵀ and its numerical rank (σ_i > rank_tolerance · max(σ_max, 1e-3 m))."""
    U, s, Vt = np.linalg.svd(A, full_matrices=True)
    scale = max(float(s[0]) if s.size else 0.0, 1e-3)
    return U, s, Vt, int(np.sum(s > rank_tolerance * scale))

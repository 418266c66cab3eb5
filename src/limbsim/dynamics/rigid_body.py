"""Inverse and forward dynamic models (seed 000 eqs 1.36–1.45; seed 002 §3.1.3), via Pinocchio.

The model is ``τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + Fv q̇ + Fs sign(q̇) − Σ J_kᵀ F_k``
(seed 000 eq 1.36). M includes the rotor inertias Ia on its diagonal, as in
seed 000 Table 1.2 (Pinocchio's armature). The last term is the joint torque that
external forces F_k applied at points of the links produce (seed 000 Appendix B);
it enters with a minus sign because F_k acts *on* the robot.

Everything is in actuated coordinates. With coupled joints (``q = G q_a + q₀``)
the model is the projection ``M_a = Gᵀ M G``, ``τ_a = Gᵀ τ`` (virtual work),
which Pinocchio's mimic joints compute in CRBA and RNEA; ABA has no mimic
joints, so q̈_a solves ``M_a q̈_a = τ_a − h_a`` (an n × n solve), and
``C_a = Gᵀ C G`` comes from the full model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pinocchio as pin

from .._checks import as_array, checked_vector

__all__ = ["PointForce", "RigidBodyDynamics", "ABA_CONVENTION"]

#: The convention every ABA call uses: the one ``pinocchio.abaInParallel`` runs, so that the batch
#: methods (:mod:`limbsim.dynamics.batch`) equal the per-call ones to the last bit, not only to rounding.
ABA_CONVENTION = pin.Convention.WORLD


@dataclass(frozen=True)
class PointForce:
    """A force applied to the robot at a point fixed in one of its frames.

    Attributes
    ----------
    frame : str
        The frame the point is fixed in (a phalanx, a fingertip).
    force : (3,) array_like
        Force on the robot, world axes [N].
    point : (3,) array_like
        Application point in the frame's coordinates [m]; default its origin.
    moment : (3,) array_like
        An additional pure moment, world axes [N·m]; default zero.
    """

    frame: str
    force: Sequence[float]
    point: Sequence[float] = (0.0, 0.0, 0.0)
    moment: Sequence[float] = field(default=(0.0, 0.0, 0.0))


class RigidBodyDynamics:
    """Dynamics of a :class:`limbsim.Robot` (mixin). All arrays (n,), SI units.

    Every result is a new array the caller may keep: Pinocchio's Python bindings
    return copies of their buffers in ``data``.
    """

    def friction_torque(self, qd) -> np.ndarray:
        """Joint friction ``Fv q̇ + Fs sign(q̇)`` [N·m or N] (seed 000 eq 1.36)."""
        qd = checked_vector(qd, self.n, "qd")
        return self.viscous * qd + self.coulomb * np.sign(qd)

    def inverse_dynamics(self, q, qd, qdd, f_ext: Sequence[PointForce] | None = None) -> np.ndarray:
        """Joint torques that produce the accelerations `qdd` (Newton–Euler, RNEA).

        Parameters
        ----------
        q, qd, qdd : (n,) array_like
            Joint positions, velocities [·/s], accelerations [·/s²].
        f_ext : sequence of PointForce, optional
            Forces applied to the robot at points of its links.

        Returns
        -------
        (n,) ndarray
            τ of seed 000 eq 1.36, friction and rotor inertia included.

        Raises
        ------
        ValueError
            Naming the argument that has the wrong shape or a NaN/inf entry.

        Examples
        --------
        >>> import numpy as np, limbsim
        >>> hand = limbsim.load("hand9")
        >>> q = hand.q_zero
        >>> bool(np.allclose(hand.inverse_dynamics(q, 0 * q, 0 * q), hand.gravity(q)))
        True
        """
        n = self.n
        q, qd, qdd = checked_vector(q, n, "q"), checked_vector(qd, n, "qd"), checked_vector(qdd, n, "qdd")
        if f_ext:
            tau = pin.rnea(self.model, self.data, q, qd, qdd, self._joint_forces(q, f_ext))
        else:
            tau = pin.rnea(self.model, self.data, q, qd, qdd)
        return tau + self.friction_torque(qd) if self.has_friction else tau

    def forward_dynamics(self, q, qd, tau, f_ext: Sequence[PointForce] | None = None) -> np.ndarray:
        """Joint accelerations under torques `tau` (articulated-body algorithm, ABA).

        Coulomb friction is ``Fs sign(q̇)``, zero at rest: sticking is left to the
        simulator, which treats it as set-valued (:mod:`limbsim.sim.friction`).

        Parameters
        ----------
        q, qd, tau : (n,) array_like
        f_ext : sequence of PointForce, optional

        Returns
        -------
        (n,) ndarray
            q̈ = M⁻¹ (τ − C q̇ − g − friction + Σ J_kᵀ F_k)  (seed 000 eq 1.45).

        Raises
        ------
        ValueError
            Naming the argument that has the wrong shape or a NaN/inf entry; or when the
            robot is a kinematic description (no mass anywhere: M = 0 has no inverse).
        """
        n = self.n
        q, qd, tau = checked_vector(q, n, "q"), checked_vector(qd, n, "qd"), checked_vector(tau, n, "tau")
        if not self.has_inertia:  # ABA would return NaN
            raise ValueError(f"robot {self.name!r} has no mass, inertia or rotor inertia anywhere: "
                             "a kinematic description has no forward dynamics")
        if self.has_friction:
            tau = tau - self.friction_torque(qd)
        if self.is_coupled:
            return self._coupled_accelerations(q, qd, tau, self._joint_forces(q, f_ext) if f_ext else None)
        if f_ext:
            return pin.aba(self.model, self.data, q, qd, tau, self._joint_forces(q, f_ext), convention=ABA_CONVENTION)
        return pin.aba(self.model, self.data, q, qd, tau, convention=ABA_CONVENTION)

    def _coupled_accelerations(self, q, qd, tau, forces=None) -> np.ndarray:
        """q̈_a of a coupled robot (no ABA for mimic joints) under τ_a and per-joint forces, no friction."""
        zero = np.zeros(self.n)
        # h_a − Gᵀ Jᵀ F: RNEA at zero acceleration, external forces included.
        h = (pin.rnea(self.model, self.data, q, qd, zero) if forces is None
             else pin.rnea(self.model, self.data, q, qd, zero, forces))
        return np.linalg.solve(pin.crba(self.model, self.data, q), tau - h)

    def mass_matrix(self, q) -> np.ndarray:
        """Inertia matrix A(q) of seed 000 eq 1.36, rotor inertias included; (n, n), symmetric."""
        return pin.crba(self.model, self.data, checked_vector(q, self.n, "q"))

    def gravity(self, q) -> np.ndarray:
        """Gravity torques g(q) (seed 000 Q of eq 1.38); (n,)."""
        return pin.computeGeneralizedGravity(self.model, self.data, checked_vector(q, self.n, "q"))

    def nonlinear_effects(self, q, qd) -> np.ndarray:
        """``C(q, q̇) q̇ + g(q) + friction(q̇)``, so that ``τ = M q̈ + nonlinear_effects``; (n,)."""
        q, qd = checked_vector(q, self.n, "q"), checked_vector(qd, self.n, "qd")
        return pin.nonLinearEffects(self.model, self.data, q, qd) + self.friction_torque(qd)

    def coriolis_matrix(self, q, qd) -> np.ndarray:
        """Coriolis and centrifugal matrix C(q, q̇) with Ṁ − 2C skew-symmetric; (n, n)."""
        q, qd = checked_vector(q, self.n, "q"), checked_vector(qd, self.n, "qd")
        if self.is_coupled:
            # Pinocchio's Coriolis matrix of a mimic model is not the projection; Gᵀ C G is,
            # and keeps Ṁ_a − 2 C_a skew because G is constant.
            G = self.coupling_matrix
            C = pin.computeCoriolisMatrix(self.full_model, self.full_data, G @ q + self.coupling_offset, G @ qd)
            return G.T @ C @ G
        return pin.computeCoriolisMatrix(self.model, self.data, q, qd)

    def _joint_forces(self, q: np.ndarray, f_ext: Sequence[PointForce]) -> list:
        """Point forces as Pinocchio's per-joint spatial forces, each in its joint's frame."""
        pin.forwardKinematics(self.model, self.data, q)
        forces = [pin.Force.Zero() for _ in range(self.model.njoints)]
        for k, pf in enumerate(f_ext):
            if not isinstance(pf, PointForce):
                raise ValueError(f"f_ext[{k}] must be a PointForce, got {type(pf).__name__}")
            fr = self.model.frames[self.frame_id(pf.frame)]
            jid = fr.parentJoint
            R = self.data.oMi[jid].rotation
            f = R.T @ as_array(pf.force, (3,), f"f_ext[{k}].force")
            m = R.T @ as_array(pf.moment, (3,), f"f_ext[{k}].moment")
            p = fr.placement.act(as_array(pf.point, (3,), f"f_ext[{k}].point"))
            forces[jid] += pin.Force(f, np.cross(p, f) + m)
        return forces

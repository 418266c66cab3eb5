"""PD control with gravity compensation: ``Γ = Kp (q^d − q) + Kv (q̇^d − q̇) + ĝ(q)``.

The simplest model-based law: only the gravity torques of the internal model
(Pinocchio's generalised gravity) are fed forward. With an exact ĝ it drives a
set-point to zero steady-state error without an integrator (Takegaki & Arimoto
1981); on a moving reference the inertial and Coriolis torques are left to the
gains. The comparison baseline between PID (seed 000 eq 2.2) and computed torque.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..robot import Robot
from .base import Controller, gain_vector
from .trajectory import Reference

__all__ = ["PDGravity"]


class PDGravity(Controller):
    """PD plus gravity compensation from an internal model.

    Parameters
    ----------
    model : Robot
        The controller's model of the robot (may differ from the plant).
    kp, kv : float or (n,) array_like
        Gains [N·m/rad], [N·m·s/rad], ≥ 0.
    tau_max : float or (n,) array_like, optional
        Torque limits [N·m].

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> from limbsim.control.trajectory import Reference
    >>> hand = limbsim.load("hand9")
    >>> ctrl = PDGravity(hand, kp=1.0, kv=0.1)
    >>> q = hand.q_zero + 0.3
    >>> ref = Reference(q, 0 * q, 0 * q)
    >>> bool(np.allclose(ctrl.torque(0.0, q, 0 * q, ref), hand.gravity(q)))
    True
    """

    title = "PD + gravity compensation"

    def __init__(self, model: Robot, kp, kv, tau_max=None):
        super().__init__(model.n, tau_max)
        self.model = model
        self.kp = gain_vector(kp, self.n, "kp")
        self.kv = gain_vector(kv, self.n, "kv")
        self._pin_model, self._pin_data = model.model, model.data

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference) -> np.ndarray:
        """PD torque plus the model's gravity torque at the measured q."""
        g = pin.computeGeneralizedGravity(self._pin_model, self._pin_data, q)
        tau = self.kp * (reference.q - q) + self.kv * (reference.qd - qd) + g
        return self.saturate(tau)

"""Computed-torque control in joint space (seed 000 eqs 2.5–2.8; seed 002 eqs 3.4–3.7).

With an internal model ``Γ = Â(q) w + Ĥ(q, q̇)`` (seed 002 eq 3.5) the robot
``Γ = A(q) q̈ + H(q, q̇)`` (eq 3.4) becomes, when  = A and Ĥ = H, the decoupled
double integrators ``q̈ = w`` (eq 3.6). ``Â w + Ĥ`` is one inverse-dynamics
(Newton–Euler) evaluation of the model at acceleration ``w``, as the theses
compute it on line ("calculándose en línea el modelo dinámico inverso por medio
del algoritmo de Newton-Euler", seed 002 §3.2.2), plus the model's friction.

The outer loop ``w`` comes in three forms, chosen by ``law``:

``"tracking"`` (default)
    ``w = q̈^d + Kv (q̇^d − q̇) + Kp (q^d − q)``: the error obeys
    ``ë + Kv ė + Kp e = 0`` and vanishes on any smooth reference (Khalil &
    Dombre 2002, eq 14.12).
``"pd"``
    ``w = Kp (q^d − q) + Kv (q̇^d − q̇)``, seed 000 eq 2.7 as printed, without
    acceleration feed-forward: the error is driven by the reference
    acceleration, ``ë + Kv ė + Kp e = q̈^d``, so it is of order ``q̈^d / Kp``.
``"pd_damping"``
    ``w = Kp (q^d − q) − Kv q̇``, seed 002 eq 3.7 with its sign corrected
    (SPEC erratum 5: printed ``+Kv q̇``, which is unstable for Kv > 0); here the
    error is of order ``Kv q̇^d / Kp`` on a moving reference.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..robot import Robot
from .base import Controller, gain_vector
from .trajectory import Reference

__all__ = ["ComputedTorque", "LAWS"]

#: The outer-loop laws ``w`` accepted by :class:`ComputedTorque`.
LAWS = ("tracking", "pd", "pd_damping")


class ComputedTorque(Controller):
    """Computed-torque (inverse-dynamics) control with an internal model.

    Parameters
    ----------
    model : Robot
        The controller's model of the robot. Pass the plant itself for exact
        compensation, or a perturbed copy (see
        :func:`limbsim.control.internal_model.perturbed_model`) to study
        robustness. Its Pinocchio data is used as scratch space: do not share a
        Robot between a controller and a plant that run concurrently.
    kp, kv : float or (n,) array_like
        Outer-loop gains [1/s²], [1/s] (they multiply errors in w, an acceleration), ≥ 0.
    law : {"tracking", "pd", "pd_damping"}
        Form of the outer loop (module docstring).
    compensate_friction : bool
        Add the model's friction ``F̂v q̇ + F̂s sign(q̇)`` to Ĥ (default True).
    tau_max : float or (n,) array_like, optional
        Actuator torque limits [N·m].

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> from limbsim.control.trajectory import Reference
    >>> hand = limbsim.load("hand9")
    >>> ctc = ComputedTorque(hand, kp=100.0, kv=20.0)
    >>> q, qd, qdd = hand.q_zero + 0.2, np.full(9, 0.1), np.full(9, 1.0)
    >>> tau = ctc.torque(0.0, q, qd, Reference(q, qd, qdd))   # on the reference: w = q̈^d
    >>> bool(np.allclose(tau, hand.inverse_dynamics(q, qd, qdd)))
    True
    """

    def __init__(self, model: Robot, kp, kv, law: str = "tracking", compensate_friction: bool = True,
                 tau_max=None):
        super().__init__(model.n, tau_max)
        if law not in LAWS:
            raise ValueError(f"law must be one of {LAWS}, got {law!r}")
        self.model = model
        self.kp = gain_vector(kp, self.n, "kp")
        self.kv = gain_vector(kv, self.n, "kv")
        self.law = law
        self.compensate_friction = bool(compensate_friction)
        self._pin_model, self._pin_data = model.model, model.data
        self._viscous = model.viscous.copy()
        self._coulomb = model.coulomb.copy()
        self._has_coulomb = bool(np.any(self._coulomb))
        self._w = np.empty(self.n)
        self._tmp = np.empty(self.n)

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference) -> np.ndarray:
        """``Â(q) w + Ĥ(q, q̇)`` for the outer loop ``w`` of :attr:`law`."""
        w, tmp = self._w, self._tmp
        # Written with out= buffers: this runs once per control tick and its cost
        # is meant to stay within a few RNEA calls.
        np.subtract(reference.q, q, out=w)
        np.multiply(w, self.kp, out=w)
        if self.law == "pd_damping":
            np.multiply(qd, self.kv, out=tmp)
            np.subtract(w, tmp, out=w)
        else:
            np.subtract(reference.qd, qd, out=tmp)
            np.multiply(tmp, self.kv, out=tmp)
            np.add(w, tmp, out=w)
            if self.law == "tracking":
                np.add(w, reference.qdd, out=w)
        tau = pin.rnea(self._pin_model, self._pin_data, q, qd, w).copy()
        if self.compensate_friction:
            np.multiply(self._viscous, qd, out=tmp)
            np.add(tau, tmp, out=tau)
            if self._has_coulomb:
                np.sign(qd, out=tmp)
                np.multiply(tmp, self._coulomb, out=tmp)
                np.add(tau, tmp, out=tau)
        return self.saturate(tau)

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

Friction compensation (``compensate_friction``) adds ``F̂v q̇ + F̂c σ`` with
σ ∈ [−1, 1] per joint. A moving joint gets ``σ = sign(q̇)``, the classical
Coulomb feed-back. That term is 0 at rest, where the plant's friction is
set-valued (stiction, :mod:`limbsim.sim.friction`): a joint whose friction-free
torque is below breakaway would never start. So inside a zero-velocity band
``|q̇| ≤ velocity_band`` σ comes from what the loop asks for instead
(Armstrong-Hélouvry, Dupont & Canudas de Wit 1994, *Automatica* 30(7) §5.2.1;
Olsson et al. 1998, *Eur. J. Control* 4(3) §7: compensation by the sign of the
desired velocity, or of the friction-free command, near zero velocity):

- ``σ = sign(q̇^d)`` while the reference moves (``|q̇^d| > velocity_band``);
- otherwise ``σ = clip(w / (Kp · deadband), −1, 1)``, the outer-loop
  command w smoothed into a ramp. At rest on target w = Kp e, so the
  compensation falls continuously to 0 as the position error enters the
  ``deadband`` [rad]: it never exceeds F̂c, never switches sign on rounding
  noise (no chatter at rest), and a stuck joint's residual error is below
  ``deadband`` when F̂c matches the plant's breakaway.

In the band σ is set to 0 where it would push against a (slow) motion: the
plant's friction already brakes that joint. So the compensation is never more
than F̂c and never opposes the measured velocity.

A robot without Coulomb friction (F̂c = 0, the shipped hand9 and arm15) runs
the same arithmetic as without these terms, bit for bit.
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
        Add the model's friction ``F̂v q̇ + F̂c σ`` to Ĥ (default True; σ in the module docstring).
    velocity_band : float
        Zero-velocity band of the Coulomb compensation [rad/s or m/s], ≥ 0 (default 1e-3).
    deadband : float
        Position error [rad or m] over which the Coulomb compensation of a joint at rest
        on a still reference ramps from 0 to F̂c, > 0 (default 1e-4).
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

    A wheel with 5 mN·m of Coulomb friction, at rest 0.01 rad short of its set-point: the
    compensation is the full F̂c in the direction of the error (with sign(q̇) it was 0).

    >>> from limbsim.models.description import parse_description
    >>> axle = ('[robot]\\nname = "wheel"\\nangle_unit = "rad"\\ngravity = [0, 0, 0]\\n[[frame]]\\nname = "axle"\\n'
    ...         'antecedent = "base"\\ntype = "revolute"\\nlimits = [-9, 9]\\nmass = 0.3\\n'
    ...         'inertia = [1e-3, 1e-3, 2e-3, 0, 0, 0]\\ncoulomb = 5e-3\\n')
    >>> wheel = Robot(parse_description(axle))
    >>> ctc = ComputedTorque(wheel, kp=100.0, kv=20.0)
    >>> at_rest = Reference(np.array([0.01]), np.zeros(1), np.zeros(1))
    >>> float(ctc.torque(0.0, np.zeros(1), np.zeros(1), at_rest)[0])   # Â Kp e + F̂c = 2e-3 + 5e-3
    0.007
    """

    title = "computed torque"

    def __init__(self, model: Robot, kp, kv, law: str = "tracking", compensate_friction: bool = True,
                 tau_max=None, velocity_band: float = 1e-3, deadband: float = 1e-4):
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
        if not (np.isfinite(velocity_band) and velocity_band >= 0):
            raise ValueError(f"velocity_band must be a finite speed >= 0, got {velocity_band!r}")
        if not (np.isfinite(deadband) and deadband > 0):
            raise ValueError(f"deadband must be a finite position error > 0, got {deadband!r}")
        self.velocity_band, self.deadband = float(velocity_band), float(deadband)
        self._w_full = self.kp * self.deadband  # |w| at which a joint at rest gets all of F̂c [1/s²·rad]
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
                np.multiply(self._coulomb_direction(qd, reference.qd, w), self._coulomb, out=tmp)
                np.add(tau, tmp, out=tau)
        return self.saturate(tau)

    def _coulomb_direction(self, qd: np.ndarray, qd_ref: np.ndarray, w: np.ndarray) -> np.ndarray:
        """σ ∈ [−1, 1] (n,) of the Coulomb compensation ``F̂c σ`` (module docstring)."""
        sigma = np.sign(qd)
        band = np.abs(qd) <= self.velocity_band
        if band.any():
            # the outer loop's demand, as a ramp over the deadband (its sign where Kp = 0)
            ramp = np.clip(np.divide(w, self._w_full, out=np.sign(w), where=self._w_full > 0), -1.0, 1.0)
            rest = np.where(np.abs(qd_ref) > self.velocity_band, np.sign(qd_ref), ramp)
            # never against a (slow) motion: the plant's friction already brakes it, and
            # F̂c more would double the braking and stop the joint short of its set-point
            rest = np.where(rest * qd >= 0.0, rest, 0.0)
            sigma = np.where(band, rest, sigma)
        return sigma

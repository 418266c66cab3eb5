"""Decentralised PID joint control with anti-windup (seed 000 eq 2.2, Fig. 2.1).

Each joint is its own loop, ``Γ = Kp (q^d − q) + Kv (q̇^d − q̇) + Ki ∫ (q^d − q) dt``,
the law the thesis presents as the industrial baseline before computed torque.
It uses no model of the robot, so gravity and coupling are fought only by the
gains and the integrator.
"""

from __future__ import annotations

import numpy as np

from .base import Controller, gain_vector
from .trajectory import Reference

__all__ = ["PID"]


class PID(Controller):
    """Decentralised PID with conditional-integration anti-windup.

    Anti-windup: at a tick where the output is saturated and the error pushes it
    further into saturation, that joint's integral is frozen (clamping). So the
    integral term can never exceed what is needed to reach the limit,
    ``|Ki·I| ≤ tau_max + |Kp e + Kv ė| + Ki |e| Δt`` on every joint.

    Parameters
    ----------
    kp, kv, ki : float or (n,) array_like
        Proportional [N·m/rad], derivative [N·m·s/rad] and integral [N·m/(rad·s)] gains, ≥ 0.
    n : int
        Number of joints (when all gains are scalars they are broadcast).
    tau_max : float or (n,) array_like, optional
        Torque limits [N·m]; without them there is no saturation and no clamping.

    Attributes
    ----------
    integral : (n,) ndarray
        ∫ (q^d − q) dt so far [rad·s].

    Examples
    --------
    >>> import numpy as np
    >>> from limbsim.control.trajectory import Reference
    >>> pid = PID(kp=10.0, kv=1.0, ki=5.0, n=1, tau_max=1.0)
    >>> ref = Reference(np.array([1.0]), np.zeros(1), np.zeros(1))
    >>> [float(pid.torque(t, np.zeros(1), np.zeros(1), ref)[0]) for t in (0.0, 0.1)]
    [1.0, 1.0]
    >>> pid.integral.tolist()   # frozen: the output was saturated
    [0.0]
    """

    title = "decentralised PID"

    stateful = True

    def __init__(self, kp, kv, ki, n: int, tau_max=None):
        super().__init__(n, tau_max)
        self.kp = gain_vector(kp, self.n, "kp")
        self.kv = gain_vector(kv, self.n, "kv")
        self.ki = gain_vector(ki, self.n, "ki")
        self.integral = np.zeros(self.n)
        self._t_last: float | None = None

    def reset(self) -> None:
        """Zero the integral and forget the last call time."""
        self.integral[:] = 0.0
        self._t_last = None

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference) -> np.ndarray:
        """PID torque; advances the integral by the time since the previous call."""
        e = reference.q - q
        pd = self.kp * e + self.kv * (reference.qd - qd)
        dt = 0.0 if self._t_last is None else t - self._t_last
        self._t_last = t
        if dt > 0:
            candidate = self.integral + e * dt
            if self.tau_max is None:
                self.integral = candidate
            else:
                unsaturated = pd + self.ki * candidate
                winding = (np.abs(unsaturated) > self.tau_max) & (np.sign(e) == np.sign(unsaturated))
                self.integral = np.where(winding, self.integral, candidate)
        return self.saturate(pd + self.ki * self.integral)

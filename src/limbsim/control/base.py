"""The controller interface shared by every joint-space controller.

A controller maps the measured joint state and the reference to joint torques.
It does not know which simulator (or which real robot) closes the loop: the
limbsim closed-loop simulator, a MuJoCo co-simulation and the grasp supervisor
all drive the same objects through two methods.

The interface
-------------
``reset()``
    Forget all internal state (integrators, the time of the last call). Call it
    before every new run.
``torque(t, q, qd, reference) -> tau``
    Joint torques to apply from time ``t`` on.

    - ``t`` : float, time [s]. Calls must come in non-decreasing ``t``; a
      stateful controller advances its state by ``t − t_previous`` (a repeated
      ``t`` advances nothing), so call it once per control tick.
    - ``q``, ``qd`` : (n,) float ndarrays, measured joint positions [rad or m]
      and velocities [/s].
    - ``reference`` : :class:`~limbsim.control.trajectory.Reference` with
      (n,) arrays ``q``, ``qd``, ``qdd`` (desired position, velocity, acceleration).
    - returns a new (n,) ndarray of torques [N·m or N], already saturated to
      ``tau_max`` when the controller has limits. The caller may keep it.

    ``torque`` does not validate its inputs (it runs thousands of times per
    simulated second): shapes and finiteness are the caller's job.

``stateful`` (attribute)
    True when the output depends on past calls (an integrator). A simulator that
    evaluates the law continuously (inside the ODE right-hand side, at trial
    times that may go back) must refuse stateful controllers.
``n`` (attribute)
    Number of joints.

Writing a controller: subclass :class:`Controller`, call
``super().__init__(n, tau_max)``, implement ``torque`` (use :meth:`saturate` on
the result) and, if it has state, ``reset``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from .trajectory import Reference

__all__ = ["Controller", "gain_vector"]


def gain_vector(value, n: int, name: str) -> np.ndarray:
    """A gain (scalar or per joint) as a finite, non-negative (n,) vector.

    Raises
    ------
    ValueError
        Naming `name` if the shape is wrong or an entry is negative or not finite.

    Examples
    --------
    >>> gain_vector(2.0, 3, "kp").tolist()
    [2.0, 2.0, 2.0]
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name} must be finite and >= 0, got {arr}")
    return arr.copy()


class Controller(ABC):
    """Base class of joint-space controllers (see the module docstring for the contract).

    Parameters
    ----------
    n : int
        Number of joints.
    tau_max : float or (n,) array_like, optional
        Actuator torque limits [N·m or N], > 0; the output is clipped to
        ``[−tau_max, tau_max]``. None (default) means unlimited.
    """

    stateful: bool = False
    #: What the controller is called in figures and summaries (a class name is not a title).
    title: str = "controller"

    def __init__(self, n: int, tau_max=None):
        if not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n must be a positive integer, got {n!r}")
        self.n = int(n)
        if tau_max is None:
            self.tau_max = None
        else:
            limits = gain_vector(tau_max, self.n, "tau_max")
            if np.any(limits == 0):
                raise ValueError(f"tau_max must be > 0, got {limits}")
            self.tau_max = limits

    def reset(self) -> None:
        """Forget internal state; stateless controllers have none."""

    @abstractmethod
    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference) -> np.ndarray:
        """Joint torques for the measured state and the reference; (n,) [N·m or N]."""

    def saturate(self, tau: np.ndarray) -> np.ndarray:
        """`tau` clipped in place to the actuator limits (unchanged without limits)."""
        if self.tau_max is not None:
            np.clip(tau, -self.tau_max, self.tau_max, out=tau)
        return tau

"""Explicit force control and hybrid force/position control (seed 000 §2.2.1–2.2.3).

Explicit force control (Fig. 2.5): a Cartesian force command f at each contact
point from the desired force f_r and the measured force f_m, mapped to joint
torques through the Jacobian transpose, ``Γ = Jᵀ f`` (eq 2.9):

==========  ======================================================================  =======
``"P"``     ``f = f_r + K_fp (f_r − f_m) − K_v Ẋ_m``                                 (2.10)
``"I"``     ``f = K_fi ∫(f_r − f_m) dt − K_v Ẋ_m``                                  (2.11)
``"PI"``    ``f = K_fp (f_r − f_m) + K_fi ∫(f_r − f_m) dt − K_v Ẋ_m``               (2.12)
``"PD"``    ``f = f_r + K_fp (f_r − f_m) + K_fd d/dt(f_r − f_m) − K_v Ẋ_m``         (2.13)
==========  ======================================================================  =======

Ẋ_m is the measured velocity of the contact point and K_v the active damping
[N·s/m]. Eq 2.14 prints ``+K_v Ẋ_m``; with the sign of eqs 2.10–2.13 (−) the
term damps, with + it pumps energy in (docs/errata.md). The force gains K_fp,
K_fi, K_fd are per Cartesian axis, as in Tables 2.3–2.4. Gravity is
compensated (``+ g(q)``) by default, so that in static contact the force the
finger exerts is the commanded f; the thesis's force-only plant has no gravity
(its grasp model is static, §2.2.3), so this changes nothing there.

Where f_m comes from (``measurement``):

``"sensor"``
    A force sensor: any callable ``(t, q, q̇) -> ForceReading`` — the limbsim
    contact model (:meth:`limbsim.contact.ContactModel.sensor`), a MuJoCo
    touch sensor, a real fingertip sensor.
``"command"``
    The thesis's estimate (Fig. 2.10, eqs 2.46–2.56): ``F̂ = (Jᵀ)⁺ τ`` from the
    torque the controller itself commands. Since that torque is ``Jᵀ f``,
    ``F̂ = M f`` (:func:`~limbsim.dynamics.force_estimation.estimation_map`),
    an algebraic loop that Simulink solves and that is solved here exactly:
    ``(I + K_fp M) f = b + K_fp f_r``. The plant never enters this loop: the
    "error" it shows is that of the law against itself (reported by
    ``limbsim reproduce``'s force_control section beside the true force).

Hybrid force/position control (Fig. 2.6) sums a position loop (computed torque)
and this force loop through a diagonal selection matrix S over the joints:
``Γ = S Γ_pos + (I − S) Γ_force``. Switching is bumpless when S moves smoothly
(:func:`selection_switch`, a quintic from one mode to the other) and the force
integrator only accumulates in proportion to the force channel's weight.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
import pinocchio as pin

from .._checks import as_array
from ..contact.reading import ForceReading
from ..dynamics.force_estimation import jacobian_estimation_map, point_joints
from ..robot import Robot
from .base import Controller, gain_vector
from .computed_torque import ComputedTorque
from .trajectory import Reference, Trajectory, hold, rest_to_rest

__all__ = ["FORCE_LAWS", "ExplicitForceControl", "HybridForcePosition", "force_profile", "release_along",
           "selection_switch"]

#: Explicit force-control laws, eqs 2.10–2.13.
FORCE_LAWS = ("P", "I", "PI", "PD")

Sensor = Callable[[float, np.ndarray, np.ndarray], ForceReading]


def force_profile(targets, rise_time: float, start: float = 0.0, initial=None) -> Trajectory:
    """A polynomial force set-point: a quintic from `initial` (default 0) to `targets` (Figs 3.4, 3.10).

    Parameters
    ----------
    targets : (k, 3) array_like
        Final forces at k contact points [N].
    rise_time : float
        Duration of the rise [s] > 0.
    start : float
        Time the rise begins [s]; before it the force is `initial`.
    initial : (k, 3) array_like, optional

    Returns
    -------
    Trajectory
        With 3k "joints": ``evaluate(t).q.reshape(k, 3)`` is the force set-point.

    Examples
    --------
    >>> prof = force_profile([[0.0, -1.0, 0.5]], rise_time=1.0)
    >>> prof.evaluate(0.5).q.reshape(1, 3).tolist()
    [[0.0, -0.5, 0.25]]
    """
    targets = np.atleast_2d(np.asarray(targets, float))
    if targets.ndim != 2 or targets.shape[1] != 3:
        raise ValueError(f"targets must have shape (k, 3), got {targets.shape}")
    if initial is None:
        initial = np.zeros_like(targets)
    else:
        initial = np.asarray(initial, float)
        if initial.size != targets.size:
            raise ValueError(f"initial must have the shape of targets {targets.shape}, got {initial.shape}")
        initial = initial.reshape(targets.shape)
    return rest_to_rest(initial.ravel(), targets.ravel(), rise_time, start)


def _axis_gains(value, k: int, name: str) -> np.ndarray:
    arr = np.asarray(value, float)
    try:
        arr = np.broadcast_to(arr, (k, 3)).copy()
    except ValueError:
        raise ValueError(f"{name} must be a scalar, (3,) per axis or (k, 3) = ({k}, 3) per point, got {arr.shape}") from None
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name} must be finite and >= 0")
    return arr


class ExplicitForceControl(Controller):
    """Explicit force control at k contact points, ``Γ = Σ J_kᵀ f_k (+ g)`` (eqs 2.9–2.14).

    Parameters
    ----------
    model : Robot
        The controller's model (Jacobians, gravity). Use a copy of the plant.
    points : sequence of (frame, point)
        Contact points whose force is controlled (fingertips, phalanx points).
    force_reference : Trajectory or (k, 3) array_like
        Desired force exerted at each point, from :func:`force_profile`, or a constant.
    law : {"P", "I", "PI", "PD"}
    kfp, kfi, kfd : float, (3,) or (k, 3) array_like
        Force gains per Cartesian axis (dimensionless, [1/s], [s]).
    kv : float or (k,) array_like
        Active damping [N·s/m].
    measurement : {"sensor", "command"}
        Where f_m comes from (module docstring).
    sensor : callable (t, q, q̇) -> ForceReading, optional
        Required for ``measurement="sensor"``; rows in the order of `points`.
    compensate_gravity : bool
        Add g(q) (default True).
    joint_damping : float or (n,) array_like
        Viscous joint damping D [N·m·s/rad] added as ``−D q̇``: it damps the
        finger's null-space motion, which Jᵀ f cannot reach (a planar
        three-joint finger pressing with a 2-D force can still fold; seed 000
        §2.2.3 notes that force control alone lets the finger take undesired
        postures). Default 0, as in the thesis.
    estimator_damping : float
        λ [m] of the damped inverse in ``measurement="command"``.
    tau_max : float or (n,) array_like, optional

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> from limbsim.control.trajectory import Reference
    >>> hand = limbsim.load("hand9")
    >>> ctrl = ExplicitForceControl(hand, [("index_tip", (0, 0, 0))], [[0.0, -1.0, 0.0]], law="P",
    ...                             kfp=1.0, measurement="command", compensate_gravity=False,
    ...                             estimator_damping=0.0)
    >>> q = np.radians([0, 0, 0, 30, 40, 20, 0, 0, 0])
    >>> tau = ctrl.torque(0.0, q, 0 * q, Reference(q, 0 * q, 0 * q))
    >>> bool(np.allclose(tau, hand.point_jacobian(q, "index_tip", (0, 0, 0)).T @ [0, -1, 0]))
    True
    """

    title = "explicit force control"

    stateful = True

    def __init__(self, model: Robot, points: Sequence[tuple[str, Sequence[float]]], force_reference, *,
                 law: str = "P", kfp=1.0, kfi=0.0, kfd=0.0, kv=0.0, measurement: str = "sensor",
                 sensor: Sensor | None = None, compensate_gravity: bool = True, joint_damping=0.0,
                 estimator_damping: float = 1e-4, tau_max=None):
        super().__init__(model.n, tau_max)
        if law not in FORCE_LAWS:
            raise ValueError(f"law must be one of {FORCE_LAWS}, got {law!r}")
        if measurement not in ("sensor", "command"):
            raise ValueError(f"measurement must be 'sensor' or 'command', got {measurement!r}")
        if measurement == "sensor" and sensor is None:
            raise ValueError("sensor is required with measurement='sensor'")
        self.model = model
        self.points = [(str(f), as_array(p, (3,), f"points[{i}] point")) for i, (f, p) in enumerate(points)]
        if not self.points:
            raise ValueError("points must name at least one contact point")
        for frame, _ in self.points:
            model.frame_id(frame)
        #: The joints that move each point: the Jacobian columns the force estimate reads.
        self.point_joints = [point_joints(model, f, p) for f, p in self.points]
        k = len(self.points)
        self.k = k
        if isinstance(force_reference, Trajectory):
            if force_reference.n != 3 * k:
                raise ValueError(f"force_reference must have 3k = {3 * k} components, got {force_reference.n}")
            self.force_reference = force_reference
        else:
            const = np.asarray(force_reference, float)
            if const.size != 3 * k:
                raise ValueError(f"force_reference must be a Trajectory or ({k}, 3) forces, got shape {const.shape}")
            const = const.reshape(k, 3)
            self.force_reference = hold(const.ravel(), 1.0)
        self.law, self.measurement, self.sensor = law, measurement, sensor
        self.kfp = _axis_gains(kfp, k, "kfp")
        self.kfi = _axis_gains(kfi, k, "kfi")
        self.kfd = _axis_gains(kfd, k, "kfd")
        self.kv = _axis_gains(np.asarray(kv, float).reshape(-1, 1) if np.ndim(kv) == 1 else kv, k, "kv")
        self.compensate_gravity = bool(compensate_gravity)
        self.joint_damping = gain_vector(joint_damping, self.n, "joint_damping")
        self.estimator_damping = float(estimator_damping)
        self.gate = np.ones(k)  # weight of the force channel per point (set by HybridForcePosition)
        self.reset()

    def reset(self) -> None:
        self._integral = np.zeros((self.k, 3))
        self._previous_error = None
        self._t_last = None
        self.last_command = np.zeros((self.k, 3))
        self.last_measured = np.zeros((self.k, 3))
        self.last_reference = np.zeros((self.k, 3))

    def desired(self, t: float) -> np.ndarray:
        """f_r at time `t`, (k, 3) [N]."""
        return self.force_reference.evaluate(t).q.reshape(self.k, 3)

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference) -> np.ndarray:
        """``Σ J_kᵀ f_k (+ g(q))`` for the law of :attr:`law`; also logs f, f_m, f_r."""
        dt = 0.0 if self._t_last is None else t - self._t_last
        self._t_last = t
        f_r = self.desired(t)
        jacobians = [self.model.point_jacobian(q, frame, point) for frame, point in self.points]
        velocity = np.array([J @ qd for J in jacobians])
        feedforward = f_r if self.law in ("P", "PD") else 0.0
        kp = self.kfp if self.law != "I" else 0.0 * self.kfp
        base = feedforward - self.kv * velocity
        if self.measurement == "sensor":
            f_m = self.sensor(t, q, qd).force
            error = f_r - f_m
            self._integrate(error, dt)
            f = base + kp * error + self._integral + self._derivative(error, dt)
        else:
            # The estimate F̂ = M f depends on the command f itself: solve (I + K_fp M) f = b + K_fp f_r.
            f = np.empty((self.k, 3))
            f_m = np.empty((self.k, 3))
            for i, (J, joints) in enumerate(zip(jacobians, self.point_joints)):
                M = jacobian_estimation_map(J[:, joints], damping=self.estimator_damping)
                rhs = base[i] + self._integral[i] + kp[i] * f_r[i]
                f[i] = np.linalg.solve(np.eye(3) + kp[i][:, None] * M, rhs)
                f_m[i] = M @ f[i]
            error = f_r - f_m
            self._integrate(error, dt)
        tau = sum(J.T @ fi for J, fi in zip(jacobians, f))
        tau = tau - self.joint_damping * qd
        if self.compensate_gravity:
            tau = tau + pin.computeGeneralizedGravity(self.model.model, self.model.data, q)
        self.last_command, self.last_measured, self.last_reference = f, np.asarray(f_m, float).copy(), f_r
        return self.saturate(tau)

    def _integrate(self, error: np.ndarray, dt: float) -> None:
        if self.law in ("I", "PI"):
            self._integral += self.gate[:, None] * self.kfi * error * dt

    def _derivative(self, error: np.ndarray, dt: float):
        previous, self._previous_error = self._previous_error, error
        if self.law != "PD" or previous is None or dt <= 0:
            return 0.0
        return self.kfd * (error - previous) / dt


def release_along(A: np.ndarray, Jd: np.ndarray, q: np.ndarray, qd: np.ndarray, reference: Reference,
                  gain: float = 1.0) -> Reference:
    """The position set-point with one force direction handed over to the force law.

    Hybrid control with a Cartesian selection ``S = I − d dᵀ`` at a contact (seed 000
    Fig. 2.6): the set-point follows the tip along ``d`` in the dynamically consistent
    direction ``A⁻¹ J_dᵀ / (J_d A⁻¹ J_dᵀ)``, so the position loop has no error, no
    velocity error and no reference acceleration along ``d``: a computed-torque outer
    loop then never accelerates the tip along ``d``, and the force law acts alone there.

    Parameters
    ----------
    A : (n, n) ndarray
        Mass matrix at q.
    Jd : (n,) ndarray
        ``dᵀ J_p``: the row of the contact point's Jacobian along the unit force direction d.
    q, qd : (n,) ndarray
        Measured joint positions and velocities.
    reference : Reference
        The position loop's set-point (q, q̇, q̈).
    gain : float
        1 hands the direction over fully, 0 not at all (a blend during a selection switch).

    Returns
    -------
    Reference
        The set-point with ``J_d (q − q_ref) = J_d (q̇ − q̇_ref) = J_d q̈_ref = 0`` at gain 1.
    """
    direction = np.linalg.solve(A, Jd)
    direction /= float(Jd @ direction)
    return Reference(reference.q + gain * direction * float(Jd @ (q - reference.q)),
                     reference.qd + gain * direction * float(Jd @ (qd - reference.qd)),
                     reference.qdd - gain * direction * float(Jd @ reference.qdd))


def selection_switch(n: int, joints, switch_time: float, blend_time: float, to_force: bool = True) -> Trajectory:
    """A smooth selection schedule S(t) (diagonal, (n,)) switching `joints` between position and force.

    S = 1 is position control, 0 force control (Fig. 2.6). The selected joints
    move from 1 to 0 (``to_force``) or 0 to 1 along a quintic over `blend_time`
    from `switch_time`; the others stay at 1. Evaluate with ``.evaluate(t).q``.

    Examples
    --------
    >>> S = selection_switch(3, [1, 2], switch_time=1.0, blend_time=0.1)
    >>> S.evaluate(0.5).q.tolist(), S.evaluate(2.0).q.tolist()
    ([1.0, 1.0, 1.0], [1.0, 0.0, 0.0])
    """
    start = np.ones(n)
    end = np.ones(n)
    joints = np.asarray(joints, int)
    if np.any((joints < 0) | (joints >= n)):
        raise ValueError(f"joints must be indices in [0, {n}), got {joints.tolist()}")
    end[joints] = 0.0
    if not to_force:
        start, end = end, start
    if not (blend_time > 0):
        raise ValueError(f"blend_time must be > 0, got {blend_time}")
    return rest_to_rest(start, end, blend_time, start=switch_time)


class HybridForcePosition(Controller):
    """``Γ = S Γ_pos + (I − S) Γ_force`` with a diagonal selection S over the joints (Fig. 2.6).

    Parameters
    ----------
    position : ComputedTorque
        The position loop (Tables 2.2/2.4 gains).
    force : ExplicitForceControl
        The force loop; its integrator is gated by the force channel's weight
        (the smallest ``1 − S_j`` over the joints that move each point).
    selection : Trajectory or (n,) array_like
        S(t) as from :func:`selection_switch`, or a constant diagonal.
    cartesian : bool
        False (default, the thesis's scheme): S selects joints, ``Γ = S Γ_pos +
        (I − S) Γ_force``; a finger whose joints all switch to force has nothing
        holding its posture. True: S only schedules the switch (its weight per
        point g = min over the point's joints of 1 − S_j), and the selection is
        Cartesian, ``I − d dᵀ`` along the force set-point's direction d at each
        point: the position loop keeps the posture and the motion across d, its
        set-point following the point along d in the dynamically consistent
        direction A⁻¹ J_dᵀ / (J_d A⁻¹ J_dᵀ) (so it never accelerates the point
        along d), and the force loop adds ``g J_dᵀ (dᵀ f)``.

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> from limbsim.control.trajectory import Reference
    >>> hand = limbsim.load("hand9")
    >>> ctc = ComputedTorque(hand, kp=100.0, kv=20.0)
    >>> fc = ExplicitForceControl(hand, [("index_tip", (0, 0, 0))], [[0, -1.0, 0]], measurement="command")
    >>> hyb = HybridForcePosition(ctc, fc, np.ones(9))          # all position
    >>> q = np.radians([10, 20, 30, 30, 40, 20, 5, 5, 5]); ref = Reference(q, 0 * q, 0 * q)
    >>> bool(np.allclose(hyb.torque(0.0, q, 0 * q, ref), ctc.torque(0.0, q, 0 * q, ref)))
    True
    """

    title = "hybrid force/position control"

    stateful = True

    def __init__(self, position: ComputedTorque, force: ExplicitForceControl, selection, cartesian: bool = False):
        super().__init__(position.n, None)
        self.cartesian = bool(cartesian)
        if force.n != position.n:
            raise ValueError(f"force has {force.n} joints, position {position.n}")
        self.position, self.force = position, force
        if isinstance(selection, Trajectory):
            self.selection = selection
        else:
            s = np.asarray(selection, float)
            if s.shape != (self.n,) or np.any((s < 0) | (s > 1)):
                raise ValueError(f"selection must be (n,) = ({self.n},) with entries in [0, 1]")
            self.selection = hold(s, 1.0)
        self._point_joints = force.point_joints
        self.last_selection = np.ones(self.n)

    def reset(self) -> None:
        self.position.reset()
        self.force.reset()

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference) -> np.ndarray:
        S = np.clip(self.selection.evaluate(t).q, 0.0, 1.0)
        gate = np.array([np.min(1.0 - S[j]) for j in self._point_joints])
        self.force.gate = gate
        self.last_selection = S
        if not self.cartesian:
            return S * self.position.torque(t, q, qd, reference) + (1.0 - S) * self.force.torque(t, q, qd, reference)
        self.force.torque(t, q, qd, reference)           # advances the force law; its command f is used below
        model = self.force.model
        A = model.mass_matrix(q) if gate.any() else None
        pushes = np.zeros(self.n)
        for k, ((frame, point), g) in enumerate(zip(self.force.points, gate)):
            f_r = self.force.last_reference[k]
            if g <= 0 or not np.any(f_r):
                continue
            d = f_r / np.linalg.norm(f_r)
            Jd = d @ model.point_jacobian(q, frame, point)
            reference = release_along(A, Jd, q, qd, reference, g)
            pushes += g * Jd * float(d @ self.force.last_command[k])
        return self.position.torque(t, q, qd, reference) + pushes

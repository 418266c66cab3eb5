"""Sampled-data stability of explicit force control against a compliant contact (seed 000 eq 2.10).

The P law ``f = f_r + K_fp (f_r − f_m) − K_v Ẋ`` feeds the measured contact force back
through a zero-order hold of period Δt. Near a resting contact the finger and the
contact are linear: with the tip displacement ``x = J δq``, the contact force the tip
exerts is ``f_m = K_c x + C_c ẋ`` (``K_c = k n nᵀ``, ``C_c = c n nᵀ + c_t (I − n nᵀ)``: the
pad spring and damper along the normal n, the stick slope of the friction across it),
and ``A δq̈ = Jᵀ (u − f_m)`` with gravity compensated. Discretised exactly over one
control period (``Φ = e^{A_c Δt}``, ``Γ = ∫₀^Δt e^{A_c s} ds B``) the loop is
``s_{k+1} = (Φ − Γ F) s_k`` with ``F = [K_fp K_c J, (K_fp C_c + K_v I) J]``.

Why a bound exists. When the contact mode is fast against Δt (a gram-scale phalanx on a
padded tip: ``√(k/m)`` of several krad/s), the contact force settles within one period to
the command, ``f_m,k+1 ≈ f_k = (1 + K_fp) f_r − K_fp f_m,k``: a map with the pole −K_fp,
so the loop rings at the Nyquist frequency for K_fp → 1 and above a bound of the order
of 1 it is unstable; a unilateral contact turns the growing oscillation into a limit
cycle that bounces the tip, the stick-slip friction lets it slide, and the finger's
unheld null space folds it off the surface. A slower contact mode (heavier phalanx,
softer pad, faster sampling) raises the bound. :func:`force_gain_limit` computes it from
the poles of the sampled loop; null-space modes of a redundant finger (the pole 1 of a
posture nothing holds) are marginal whatever K_fp and are left out of the judgement.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from .._checks import as_array, checked_vector
from ..dynamics.force_estimation import point_joints

__all__ = ["explicit_force_poles", "force_gain_limit"]

#: Poles this close to 1 belong to the unheld null space (a double integrator), not to the force loop.
NULL_SPACE_TOLERANCE = 1e-6


def explicit_force_poles(robot, q, frame: str, point, normal, kfp: float, kv: float, dt: float, *,
                         stiffness: float, damping: float, stick_damping: float) -> np.ndarray:
    """Poles of the sampled explicit P force loop at a resting contact (module docstring).

    Parameters
    ----------
    robot : Robot
        The finger's model (mass matrix with rotor inertias, point Jacobian).
    q : (n,) array_like
        Posture at the contact [rad].
    frame : str
        Frame of the contact point; ``point`` (3,) its position in that frame [m].
    normal : (3,) array_like
        Outward normal of the surface at the contact (toward the finger), world axes.
    kfp : float
        Proportional force gain K_fp (the same on every axis) [-] ≥ 0.
    kv : float
        Active damping K_v [N·s/m] ≥ 0.
    dt : float
        Control period Δt [s] > 0 (zero-order hold).
    stiffness, damping, stick_damping : float
        The contact law's k [N/m], c [N·s/m] and friction stick slope c_t [N·s/m]
        (:class:`limbsim.contact.ContactModel`).

    Returns
    -------
    (2m,) ndarray of complex
        Poles of ``Φ − Γ F`` over the m joints that move the point, sorted by decreasing modulus,
        without the marginal null-space poles (|λ − 1| < 1e-6). The loop is stable iff all |λ| < 1.

    Examples
    --------
    The index tip of hand9 at (MCP, PIP, DIP) = (30°, 40°, 20°) pressing a 5 kN/m pad along its
    flexion direction, K_v = 1 N·s/m at 10 kHz: K_fp = 1 is stable, 2 is not (the pole near −1):

    >>> import numpy as np, limbsim
    >>> hand = limbsim.load("hand9")
    >>> q = np.radians([0, 0, 0, 30, 40, 20, 0, 0, 0])
    >>> J = hand.point_jacobian(q, "index_tip", (0, 0, 0))
    >>> press = J[:, 3:6].sum(axis=1) / np.linalg.norm(J[:, 3:6].sum(axis=1))
    >>> contact = dict(stiffness=5e3, damping=5.0, stick_damping=5.0)
    >>> [round(float(abs(explicit_force_poles(hand, q, "index_tip", (0, 0, 0), -press, k, 1.0, 1e-4,
    ...                                       **contact)[0])), 3) for k in (1.0, 2.0)]
    [0.885, 1.086]
    """
    q = checked_vector(q, robot.n, "q")
    n = as_array(normal, (3,), "normal")
    n = n / np.linalg.norm(n)
    for name, value in (("kfp", kfp), ("kv", kv), ("stiffness", stiffness), ("damping", damping),
                        ("stick_damping", stick_damping)):
        if not (np.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be finite and >= 0, got {value}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be > 0, got {dt}")
    joints = point_joints(robot, frame, point)
    J = robot.point_jacobian(q, frame, point)[:, joints]
    A_inv = np.linalg.inv(robot.mass_matrix(q))[np.ix_(joints, joints)]
    Kc = stiffness * np.outer(n, n)
    Cc = damping * np.outer(n, n) + stick_damping * (np.eye(3) - np.outer(n, n))
    m = len(joints)
    # Continuous plant s = (δq, δq̇): A δq̈ = Jᵀ (u − K_c J δq − C_c J δq̇), input u (3,).
    Ac = np.block([[np.zeros((m, m)), np.eye(m)], [-A_inv @ J.T @ Kc @ J, -A_inv @ J.T @ Cc @ J]])
    Bc = np.vstack([np.zeros((m, 3)), A_inv @ J.T])
    augmented = expm(np.block([[Ac, Bc], [np.zeros((3, 2 * m + 3))]]) * dt)   # exact ZOH discretisation
    Phi, Gamma = augmented[:2 * m, :2 * m], augmented[:2 * m, 2 * m:]
    F = np.hstack([kfp * Kc @ J, (kfp * Cc + kv * np.eye(3)) @ J])           # u_k = −F s_k
    poles = np.linalg.eigvals(Phi - Gamma @ F)
    poles = poles[np.abs(poles - 1.0) >= NULL_SPACE_TOLERANCE]
    return poles[np.argsort(-np.abs(poles))]


def force_gain_limit(robot, q, frame: str, point, normal, kv: float, dt: float, *, stiffness: float,
                     damping: float, stick_damping: float, kfp_max: float = 1e3) -> float:
    """The largest K_fp for which the sampled explicit P force loop is stable (module docstring).

    Parameters are those of :func:`explicit_force_poles` (without `kfp`); `kfp_max` bounds the search.

    Returns
    -------
    float
        K_fp* such that every K_fp in [0, K_fp*) gives poles inside the unit circle (to 1e-4
        relative), `kfp_max` if the loop is stable up to it; 0.0 if it is unstable already at 0.

    Raises
    ------
    ValueError
        On the arguments (:func:`explicit_force_poles`).

    Notes
    -----
    With an isotropic contact damping in the finger's plane (c = c_t) the binding mode is the
    lightest principal direction of the tip's operational-space inertia ``(J A⁻¹ Jᵀ)⁻¹``, m_min:
    a mass whose damper c acts continuously and whose sampled feedback ``K_fp c + K_v`` acts
    through the hold has the pole ``e^{−cΔt/m}(1 + b) − b``, ``b = K_fp + K_v/c``, which reaches
    −1 at ``K_fp* = coth(c Δt / 2 m_min) − K_v / c ≈ 2 m_min / (c Δt)``; the pad stiffness moves
    the exact bound by 1–4 % (10–5 kHz on a gram-scale phalanx).

    Examples
    --------
    >>> import numpy as np, limbsim
    >>> hand = limbsim.load("hand9")
    >>> q = np.radians([0, 0, 0, 30, 40, 20, 0, 0, 0])
    >>> J = hand.point_jacobian(q, "index_tip", (0, 0, 0))
    >>> press = J[:, 3:6].sum(axis=1) / np.linalg.norm(J[:, 3:6].sum(axis=1))
    >>> round(force_gain_limit(hand, q, "index_tip", (0, 0, 0), -press, kv=1.0, dt=1e-4, stiffness=5e3,
    ...                        damping=5.0, stick_damping=5.0), 2)
    1.87
    """
    radius = lambda k: float(np.abs(explicit_force_poles(  # noqa: E731
        robot, q, frame, point, normal, k, kv, dt, stiffness=stiffness, damping=damping,
        stick_damping=stick_damping)).max(initial=0.0))
    if radius(0.0) >= 1.0:
        return 0.0
    grid = np.concatenate([np.linspace(0.0, 10.0, 101)[1:], np.geomspace(10.0, kfp_max, 60)[1:]])
    low = 0.0
    for high in grid:   # first crossing on a grid, then bisection: the radius need not be monotonic
        if radius(high) >= 1.0:
            break
        low = high
    else:
        return float(kfp_max)
    while high - low > 1e-4 * high:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if radius(mid) < 1.0 else (low, mid)
    return float(low)

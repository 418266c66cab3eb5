"""The whole sampled position loop of a one-axis servo, as it is deployed (issue #17 item 5).

One call of :meth:`ControlLoop.step` per sample, from the set-point and the measured position
y [m] to the driver voltage [V], does what the evaluated loop does and nothing else:

1. **reference path** (2-DOF prefilter): a new set-point starts a rest-to-rest path from the
   current reference, of duration ``ramp_time`` (0: a step), shaped by the quintic or by a
   tabulated :class:`PathShape` (e.g. :func:`smooth_bang_bang`, near time-optimal);
2. **feed-forward**: the nominal model's voltage along the path (:class:`InverseDynamics`);
3. **feedback**: the discrete controller on e = r − y, scaled by its gain schedule σ(y)
   (:class:`.DiscreteController`), plus an optional filter on the reference (a 2-DOF term:
   −D(s)·r turns a PID's derivative on the error into a derivative on the measurement);
4. **friction compensation** (optional): + friction·tanh(e/friction_band), the nominal Coulomb
   force in volts pushed in the direction of the tracking error, so a slider that lags the
   path on an unknown friction is not left creeping in Coulomb's smoothing band;
   **dead-zone compensation**: + offset·tanh(u/offset_band) (seed 001 §4.2: the ±1.5 V offset);
5. **saturation** ±``saturation`` with **anti-windup by conditioning** (Hanus): the state
   advances with the realisable reference, the one that would have produced the output the
   saturation let through, x[k+1] = A·x + B·(e + δ), δ = −(u_cmd − u)/(σ·D + D_F). For a
   controller with a zero outside the unit circle an observer gain is used instead
   (:func:`conditioning_gain`).

The state update is written incrementally, x[k+1] = x[k] + ((A − I)·x[k] + B·e[k]): the same
numbers in exact arithmetic, but a near-integrator's slow pole (A ≈ 1 − 1e-6) survives single
precision, where A·x would lose the increment in the rounding of x. :mod:`.loop_c` writes this
same step as C. All arrays are per run of a batch: state (N, n), inputs (N,).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .discrete import DiscreteController

__all__ = ["InverseDynamics", "ControlLoop", "PathShape", "conditioning_gain", "quintic", "smooth_bang_bang"]


def quintic(tau):
    """Shape s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ of the rest-to-rest path and its derivatives in τ.

    Examples
    --------
    >>> [float(v) for v in quintic(0.5)]
    [0.5, 1.875, 0.0]
    """
    tau = np.asarray(tau, dtype=float)
    t2 = tau * tau
    return (t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau)), t2 * (30.0 + tau * (-60.0 + 30.0 * tau)),
            tau * (60.0 + tau * (-180.0 + 120.0 * tau)))


def _lerp(table: np.ndarray, s) -> np.ndarray:
    """`table` at fractional index s, linear between points and held at the ends (as the C code does it)."""
    s = np.clip(s, 0.0, table.size - 1.0)
    i = np.minimum(s.astype(int), table.size - 2)
    return table[i] + (s - i) * (table[i + 1] - table[i])


@dataclass(frozen=True)
class PathShape:
    """A rest-to-rest path shape s(τ) with s(0) = 0, s(1) = 1 and its derivatives ds/dτ, d²s/dτ²,
    tabulated on a uniform grid of τ ∈ [0, 1] and interpolated linearly (the C export does the same).

    Attributes
    ----------
    s, ds, dds : (n,) ndarray
        The shape and its first and second derivatives in τ on τ_i = i/(n − 1).
    name : str
        What the shape is, for the report and the C file's header.

    Examples
    --------
    >>> tau = np.linspace(0.0, 1.0, 101)
    >>> p = PathShape(*quintic(tau), name="quintic")
    >>> [round(float(v), 6) for v in p(0.5)]
    [0.5, 1.875, 0.0]
    """

    s: np.ndarray
    ds: np.ndarray
    dds: np.ndarray
    name: str = "tabulated"

    def __post_init__(self):
        arrays = [np.asarray(getattr(self, k), dtype=float).ravel() for k in ("s", "ds", "dds")]
        if arrays[0].size < 2 or not all(a.size == arrays[0].size and np.all(np.isfinite(a)) for a in arrays):
            raise ValueError("s, ds and dds must be finite tables of the same length ≥ 2")
        if abs(arrays[0][0]) > 1e-12 or abs(arrays[0][-1] - 1.0) > 1e-12:
            raise ValueError(f"a rest-to-rest shape runs from s(0) = 0 to s(1) = 1, got {arrays[0][0]!r} … {arrays[0][-1]!r}")
        for k, a in zip(("s", "ds", "dds"), arrays):
            object.__setattr__(self, k, a)

    def __call__(self, tau):
        """(s, ds/dτ, d²s/dτ²) at τ (clipped to [0, 1])."""
        x = np.asarray(tau, dtype=float) * (self.s.size - 1)
        return _lerp(self.s, x), _lerp(self.ds, x), _lerp(self.dds, x)


def smooth_bang_bang(accel_fraction: float = 0.5, ramp_fraction: float = 0.1, n: int = 1001,
                     oversample: int = 20) -> PathShape:
    """A near time-optimal rest-to-rest shape: constant acceleration for the first `accel_fraction`
    of the path, constant deceleration for the rest (a bang-bang path), each phase entered and left
    through half-cosine ramps over `ramp_fraction` of its length (bounded jerk, zero acceleration
    at both ends, so a feed-forward along it starts and ends at the static voltage).

    Against the quintic's peak acceleration 5.77·d/T² it needs about 4/(1 − ramp_fraction)·d/T²
    for a symmetric path (bang-bang: 4·d/T²). An accel_fraction above ½ accelerates longer and
    brakes harder, which suits a plant whose damping helps the braking. The deceleration level
    follows from ∫s″ dτ = 0; the shape is integrated by the trapezoidal rule on `oversample`·(n − 1)
    intervals and scaled to s(1) = 1.

    Parameters
    ----------
    accel_fraction : float
        Share of the path spent accelerating, in (0, 1).
    ramp_fraction : float
        Share of each phase spent on each of its two ramps, in (0, ½].
    n : int
        Points of the table (≥ 2).
    oversample : int
        Integration intervals per table interval.

    Returns
    -------
    PathShape

    Examples
    --------
    >>> p = smooth_bang_bang(0.5, 0.1)
    >>> round(float(p(0.5)[0]), 6), round(float(p.dds.max()), 2), float(p.dds[0]), round(float(p.ds[-1]), 9)
    (0.5, 4.44, 0.0, 0.0)
    """
    if not 0 < accel_fraction < 1:
        raise ValueError(f"accel_fraction must lie in (0, 1), got {accel_fraction!r}")
    if not 0 < ramp_fraction <= 0.5:
        raise ValueError(f"ramp_fraction must lie in (0, 0.5], got {ramp_fraction!r}")
    if n < 2 or oversample < 1:
        raise ValueError(f"n must be ≥ 2 and oversample ≥ 1, got {n!r}, {oversample!r}")
    tau = np.linspace(0.0, 1.0, oversample * (n - 1) + 1)

    def plateau(t0, t1):   # 1 on [t0, t1] with half-cosine ramps of width ramp_fraction·(t1 − t0) inside it
        w = ramp_fraction * (t1 - t0)
        edge = np.clip(np.minimum(tau - t0, t1 - tau) / w, 0.0, 1.0)
        return np.where((tau >= t0) & (tau <= t1), 0.5 - 0.5 * np.cos(np.pi * edge), 0.0)

    def integral(f):   # cumulative trapezoid from τ = 0
        return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(tau))])

    up, down = plateau(0.0, accel_fraction), plateau(accel_fraction, 1.0)
    acc = up - integral(up)[-1] / integral(down)[-1] * down   # ∫ acc = 0: the path ends at rest
    vel = integral(acc)
    pos = integral(vel)
    scale = pos[-1]
    pick = slice(None, None, oversample)
    s = pos[pick] / scale
    s[-1] = 1.0
    return PathShape(s, vel[pick] / scale, acc[pick] / scale,
                     name=f"smooth bang-bang (accelerating {accel_fraction:g} of the path, ramps {ramp_fraction:g} of each phase)")


@dataclass(frozen=True)
class InverseDynamics:
    """Nominal one-axis model for the feed-forward voltage [V]:

        u_ff = (S(r)·r̈ + ½·S'(r)·ṙ² − Q_g(r) + damping·ṙ + coulomb·tanh(ṙ/v_s)) / k_f

    Attributes
    ----------
    x0, dx : float
        First point [m] and spacing [m] of the uniform grid of the tables.
    S, dS, Qg : (n,) ndarray
        Generalised inertia [kg], its derivative [kg/m] and the generalised gravity force [N].
    kf : float
        Force per volt [N/V].
    damping, coulomb, vs : float
        Viscous + back-EMF coefficient [N·s/m], Coulomb force [N], its smoothing speed [m/s].

    Examples
    --------
    >>> m = InverseDynamics(0.0, 1.0, np.array([2.0, 2.0]), np.zeros(2), np.zeros(2), 0.5, 0.0, 0.0, 1.0)
    >>> float(m.voltage(0.5, 0.0, 1.0))   # S·r̈/k_f
    4.0
    """

    x0: float
    dx: float
    S: np.ndarray
    dS: np.ndarray
    Qg: np.ndarray
    kf: float
    damping: float
    coulomb: float
    vs: float

    def __post_init__(self):
        for name in ("S", "dS", "Qg"):
            a = np.asarray(getattr(self, name), dtype=float).ravel()
            if a.size < 2 or not np.all(np.isfinite(a)):
                raise ValueError(f"{name} must be a finite table of at least 2 points")
            object.__setattr__(self, name, a)
        if not self.S.size == self.dS.size == self.Qg.size:
            raise ValueError("S, dS and Qg must have the same number of points")
        for name in ("x0", "dx", "kf", "damping", "coulomb", "vs"):
            v = float(getattr(self, name))
            if not math.isfinite(v) or (name in ("dx", "kf", "vs") and v <= 0) or (name in ("damping", "coulomb") and v < 0):
                raise ValueError(f"{name} must be finite{' and positive' if name in ('dx', 'kf', 'vs') else ''}, got {v!r}")
            object.__setattr__(self, name, v)

    def lookup(self, table: np.ndarray, r) -> np.ndarray:
        """`table` interpolated linearly at r [m] (held at the ends), as the C code does it."""
        return _lerp(table, (np.asarray(r, dtype=float) - self.x0) / self.dx)

    def voltage(self, r, rd, rdd) -> np.ndarray:
        """The feed-forward voltage [V] at position r [m], speed ṙ [m/s], acceleration r̈ [m/s²]."""
        force = (self.lookup(self.S, r) * rdd + 0.5 * self.lookup(self.dS, r) * rd * rd - self.lookup(self.Qg, r)
                 + self.damping * rd + self.coulomb * np.tanh(rd / self.vs))
        return force / self.kf


def conditioning_gain(K: DiscreteController, F: DiscreteController | None = None,
                      radius: float = 0.999) -> tuple[np.ndarray, str]:
    """How the loop's anti-windup corrects the controller state; returns (L, method).

    **Conditioning** (Hanus): the state is advanced with the *realisable reference*, the
    reference that would have produced the realised output, r + δ with
    δ = −(u_cmd − u)/(σ·D + D_F) (D_F the feedthrough of the reference filter F, 0 without
    one), so x and F's state both move by B·δ, B_F·δ. Under saturation the controller then runs
    on its zeros from r, the eigenvalues of A − B·C/D (with F: of the combined r → u system).
    Used when every one lies in |z| ≤ 1 (Tustin maps a strictly proper controller's zero at
    infinity to z = −1, a mode that neither grows nor decays); L is then None.

    **Observer** (otherwise; F must be None): x += L·(u − u_cmd)/σ with L placing A − L·C at
    the zeros, those outside |z| ≤ `radius` moved onto it.

    Examples
    --------
    >>> import control
    >>> pi = DiscreteController.from_continuous(control.tf([2.0, 10.0], [1.0, 0.0]), 1e-3)   # 2 + 10/s
    >>> conditioning_gain(pi)
    (None, 'conditioning')
    """
    n = K.order
    A, B, C, D = K.A, K.B, K.C, K.D
    if F is not None:
        A = np.block([[K.A, np.zeros((n, F.order))], [np.zeros((F.order, n)), F.A]])
        B, C, D = np.concatenate([K.B, F.B]), np.concatenate([K.C, F.C]), K.D + F.D
    if A.shape[0] == 0:
        return None, "conditioning"
    if abs(D) > 1e-12 * (np.abs(C).max() + 1e-300):
        zeros = np.linalg.eigvals(A - np.outer(B / D, C))
        if np.max(np.abs(zeros)) <= 1 + 1e-12:
            return None, "conditioning"
        if F is not None:
            raise ValueError("the controller with its reference filter has a zero outside the unit circle: "
                             "conditioning would make it unstable under saturation")
        poles = np.where(np.abs(zeros) > radius, zeros / np.abs(zeros) * radius, zeros)
    else:
        if F is not None:
            raise ValueError("a reference filter needs a controller with feedthrough (D + D_F ≠ 0) to be conditioned")
        poles = np.linspace(radius - 0.01 * n, radius, n)
    from scipy.signal import place_poles

    # distinct poles (single output): nudge repeated ones apart
    poles = np.sort_complex(poles)
    for i in range(1, n):
        if abs(poles[i] - poles[i - 1]) < 1e-6:
            poles[i] = poles[i - 1] * (1 - 1e-4)
    L = place_poles(K.A.T, K.C.reshape(-1, 1), poles).gain_matrix.ravel()
    return L, "observer"


@dataclass
class ControlLoop:
    """The deployed loop: reference path, feed-forward, scheduled feedback, dead-zone offset,
    saturation with anti-windup (module docstring). Units: m, s, V.

    Attributes
    ----------
    feedback : DiscreteController
        e = r − y [m] → voltage [V], with its optional gain schedule on y.
    ramp_time : float
        Duration of the reference path [s]; 0 for steps.
    path : PathShape or None
        Shape of the reference path; None: the quintic.
    feedforward : InverseDynamics or None
        Needs ramp_time > 0.
    offset, offset_band : float
        Dead-zone compensation offset·tanh(u/offset_band) [V]; offset 0 for none.
    saturation : float
        Driver voltage limit [V] (inf for none).
    anti_windup : bool
        Condition the controller state on the saturated output.
    reference_filter : DiscreteController or None
        A discrete filter on r [m] added to the output (no schedule), e.g. −D(s) of a PID.
    friction, friction_band : float
        Error-driven Coulomb compensation friction·tanh(e/friction_band) [V, m]; friction 0 for none.

    Examples
    --------
    >>> import control
    >>> K = DiscreteController.from_continuous(control.tf([2.0, 10.0], [1.0, 0.0]), 1e-3)
    >>> loop = ControlLoop(K, saturation=1.0)
    >>> loop.reset()
    >>> u = [float(loop.step(1.0, 0.0)[0]) for _ in range(3)]   # held at the limit, no wind-up
    >>> u, bool(abs(loop.x[0, 0]) < 1.0)
    ([1.0, 1.0, 1.0], True)
    """

    feedback: DiscreteController
    ramp_time: float = 0.0
    feedforward: InverseDynamics | None = None
    offset: float = 0.0
    offset_band: float = 0.05
    saturation: float = math.inf
    anti_windup: bool = True
    reference_filter: DiscreteController | None = None
    friction: float = 0.0
    friction_band: float = 1e-4
    path: PathShape | None = None

    def __post_init__(self):
        if self.path is not None and not isinstance(self.path, PathShape):
            raise TypeError(f"path must be a PathShape or None, got {type(self.path).__name__}")
        if not isinstance(self.feedback, DiscreteController):
            raise TypeError(f"feedback must be a DiscreteController, got {type(self.feedback).__name__}")
        for name, low in (("ramp_time", 0.0), ("offset", 0.0), ("friction", 0.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= low):
                raise ValueError(f"{name} must be finite and ≥ 0, got {v!r}")
        for name in ("offset_band", "friction_band"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if not self.saturation > 0:
            raise ValueError(f"saturation must be positive, got {self.saturation!r}")
        if self.feedforward is not None and self.ramp_time == 0:
            raise ValueError("feedforward needs a reference path: set ramp_time > 0")
        rf = self.reference_filter
        if rf is not None and (not isinstance(rf, DiscreteController) or rf.Ts != self.feedback.Ts or rf.schedule is not None):
            raise ValueError("reference_filter must be an unscheduled DiscreteController with the feedback's Ts")
        self.aw_gain, self.aw_method = conditioning_gain(self.feedback, rf) if self.anti_windup else (None, "none")
        self.reset()

    @property
    def Ts(self) -> float:
        return self.feedback.Ts

    @property
    def ramp_samples(self) -> int:
        """Length of the reference path in samples (the path is sampled at k·Ts, k = 0 … this)."""
        return int(round(self.ramp_time / self.Ts))

    def reset(self, n: int = 1, position=0.0) -> None:
        """Zero controller states for a batch of `n` runs at rest at `position` [m] (the reference starts there)."""
        self.x = np.zeros((n, self.feedback.order))
        self.xf = np.zeros((n, 0 if self.reference_filter is None else self.reference_filter.order))
        self.r_from = np.broadcast_to(np.asarray(position, dtype=float), (n,)).copy()
        self.r_to = self.r_from.copy()
        self.k = np.zeros(n, dtype=int)
        self.u_cmd = self.u_ctrl = np.zeros(n)

    def reference(self):
        """(r, ṙ, r̈) of the path at the current sample."""
        d = self.r_to - self.r_from
        if self.ramp_time == 0:
            return self.r_to.copy(), np.zeros_like(d), np.zeros_like(d)
        T = self.ramp_time
        s, ds, dds = (quintic if self.path is None else self.path)(np.minimum(self.k * self.Ts / T, 1.0))
        return self.r_from + d * s, d * ds / T, d * dds / (T * T)

    def step(self, setpoint, y) -> np.ndarray:
        """One sample: the driver voltage u [V] for the set-point [m] and measured position y [m]
        (scalars or (N,) arrays), then the state update. ``u_cmd`` (before the saturation) and
        ``u_ctrl`` (feedback + feed-forward) of this sample stay as attributes."""
        y = np.broadcast_to(np.asarray(y, dtype=float), self.r_to.shape)
        setpoint = np.broadcast_to(np.asarray(setpoint, dtype=float), self.r_to.shape)
        new = setpoint != self.r_to
        if np.any(new):   # a new set-point: the path restarts from where the reference is now
            self.r_from = np.where(new, self.reference()[0], self.r_from)
            self.r_to = np.where(new, setpoint, self.r_to)
            self.k = np.where(new, 0, self.k)
        r, rd, rdd = self.reference()
        K = self.feedback
        e = r - y
        sigma = K.gain_at(y)
        u = sigma * (self.x @ K.C + K.D * e)
        F = self.reference_filter
        if F is not None:
            u = u + self.xf @ F.C + F.D * r
        if self.feedforward is not None:
            u = u + self.feedforward.voltage(r, rd, rdd)
        if self.friction > 0:
            u = u + self.friction * np.tanh(e / self.friction_band)
        u_cmd = u + self.offset * np.tanh(u / self.offset_band) if self.offset > 0 else u
        u_out = np.clip(u_cmd, -self.saturation, self.saturation)
        # anti-windup: the state advances as if the controller had produced the output it realised
        clipped = u_cmd - u_out
        dx = self.x @ (K.A - np.eye(K.order)).T + np.outer(e, K.B)
        if self.aw_method == "conditioning":
            delta = -clipped / (sigma * K.D + (0.0 if F is None else F.D))   # realisable reference r + δ
            dx = dx + np.outer(delta, K.B)
        elif self.aw_method == "observer":
            dx = dx - np.outer(clipped / sigma, self.aw_gain)
        if F is not None:
            rr = r + delta if self.aw_method == "conditioning" else r
            self.xf = self.xf + (self.xf @ (F.A - np.eye(F.order)).T + np.outer(rr, F.B))
        self.x = self.x + dx
        self.k = np.minimum(self.k + 1, self.ramp_samples + 1)
        self.u_cmd, self.u_ctrl = u_cmd, u
        return u_out

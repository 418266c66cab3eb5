"""A PID tuned on the same linear plant, for comparison (seed 001 §4.2, Figs 4.6–4.7).

The thesis used Simulink's PID Tuner; limbsim tunes by pole placement on the
second-order plant G(s) = b/(s² + a1·s + a0): the closed-loop characteristic polynomial
(with the derivative filter neglected) is set to (s + ω)³, ω = 3/t_r for a target
response time t_r. The derivative is filtered with a time constant T_f = 1/(N·ω).

The derivative acts on the measurement, not on the error (:func:`derivative_on_measurement`):
the loop is the same, but a reference step no longer passes through Kd·s (on the finger a
1.7 cm step gave a 188 V kick).
"""

from __future__ import annotations

import math

import control
import numpy as np

__all__ = ["tune_pid", "derivative_on_measurement"]


def tune_pid(G, response_time: float = 0.2, filter_ratio: float = 10.0) -> tuple[control.TransferFunction, dict]:
    """PID ``Kp + Ki/s + Kd·s/(T_f·s + 1)`` for a plant b/(s² + a1·s + a0).

    Parameters
    ----------
    G : control system with a second-order denominator and constant numerator
    response_time : float
        Target response time t_r [s] (> 0); the triple closed-loop pole is at −3/t_r.
    filter_ratio : float
        N in T_f = 1/(N·ω) (> 0).

    Returns
    -------
    (C, gains) : the controller (error [m] → voltage [V]) and {"kp", "ki", "kd", "tf"}.

    Examples
    --------
    >>> C, g = tune_pid(control.tf([2.0], [1.0, 3.0, 0.0]), response_time=0.3)
    >>> round(g["kp"], 3), round(g["ki"], 3)
    (150.0, 500.0)
    """
    if not (math.isfinite(response_time) and response_time > 0):
        raise ValueError(f"response_time must be positive, got {response_time!r}")
    if not (math.isfinite(filter_ratio) and filter_ratio > 0):
        raise ValueError(f"filter_ratio must be positive, got {filter_ratio!r}")
    tf = control.tf(G)
    num = np.trim_zeros(np.atleast_1d(np.squeeze(tf.num[0][0])), "f")
    den = np.atleast_1d(np.squeeze(tf.den[0][0]))
    if len(num) != 1 or len(den) != 3:
        raise ValueError(f"G must be b/(s^2 + a1 s + a0); got numerator {num} and denominator {den}")
    b, (_, a1, a0) = num[0] / den[0], den / den[0]
    w = 3.0 / response_time
    # s^3 + (a1 + b kd) s^2 + (a0 + b kp) s + b ki = s^3 + 3w s^2 + 3w^2 s + w^3
    kd = (3 * w - a1) / b
    kp = (3 * w * w - a0) / b
    ki = w ** 3 / b
    tfilt = 1.0 / (filter_ratio * w)
    s = control.tf("s")
    C = kp + ki / s + kd * s / (tfilt * s + 1)
    return C, {"kp": float(kp), "ki": float(ki), "kd": float(kd), "tf": float(tfilt)}


def derivative_on_measurement(gains: dict) -> control.TransferFunction:
    """The reference filter F(s) = −Kd·s/(T_f·s + 1) that, added to the PID on the error,
    leaves the derivative on the measurement only: PID(e) + F·r = Kp·e + Ki/s·e − Kd·s/(T_f·s + 1)·y.

    Examples
    --------
    >>> F = derivative_on_measurement({"kd": 2.0, "tf": 0.01})
    >>> round(float(control.evalfr(F, 1e6j).real), 3)   # −Kd/T_f at high frequency
    -200.0
    """
    s = control.tf("s")
    return -gains["kd"] * s / (gains["tf"] * s + 1)

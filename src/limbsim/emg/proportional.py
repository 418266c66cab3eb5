"""Proportional myoelectric control: the activation level sets a closing speed or a grip force.

Above a dead zone (which keeps the resting noise floor from moving the hand)
the command grows with the level, ``u = ((level − d) / (1 − d))^p`` clipped to
[0, 1], with ``p = 1`` linear and ``p > 1`` giving finer control at low effort.
As a speed command the closure (0 open … 1 closed) integrates ``u · max_rate``;
as a force command the set-point is ``u · max_force``, for a force controller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ProportionalConfig", "proportional_command", "closure_from_speed", "force_setpoint"]


@dataclass(frozen=True)
class ProportionalConfig:
    """Dead zone, shape and scale of the proportional map.

    Attributes
    ----------
    dead_zone : float
        Level below which the command is zero, 0 ≤ d < 1.
    exponent : float
        Shape p > 0 of the map.
    max_rate : float
        Closing speed at full command [closure/s] (1/s closes the hand in 1 s).
    max_force : float
        Force set-point at full command [N].
    """

    dead_zone: float = 0.1
    exponent: float = 1.0
    max_rate: float = 1.0
    max_force: float = 10.0

    def __post_init__(self):
        if not 0 <= self.dead_zone < 1:
            raise ValueError(f"dead_zone must lie in [0, 1), got {self.dead_zone}")
        for name in ("exponent", "max_rate", "max_force"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")


def proportional_command(level, config: ProportionalConfig = ProportionalConfig()) -> np.ndarray:
    """Command u ∈ [0, 1] for normalised levels.

    Examples
    --------
    >>> proportional_command([0.05, 0.1, 0.55, 1.0]).round(6).tolist()
    [0.0, 0.0, 0.5, 1.0]
    """
    x = np.asarray(level, dtype=float)
    return np.clip((x - config.dead_zone) / (1 - config.dead_zone), 0.0, 1.0) ** config.exponent


def closure_from_speed(level, sample_rate: float, config: ProportionalConfig = ProportionalConfig(),
                       initial: float = 0.0) -> np.ndarray:
    """Hand closure (0 … 1) when the level commands the closing speed.

    Parameters
    ----------
    level : (n,) array_like
        Normalised activation.
    sample_rate : float
        [Hz]
    initial : float
        Closure at the first sample.

    Returns
    -------
    (n,) ndarray
        Closure after each sample, saturating at 1 (fully closed).

    Examples
    --------
    >>> round(float(closure_from_speed(np.full(100, 0.55), 100.0)[-1]), 6)   # u = 0.5 for 1 s
    0.5
    """
    if not sample_rate > 0:
        raise ValueError(f"sample_rate must be positive, got {sample_rate}")
    rate = proportional_command(level, config) * config.max_rate / sample_rate
    return np.minimum(initial + np.cumsum(rate), 1.0)


def force_setpoint(level, config: ProportionalConfig = ProportionalConfig()) -> np.ndarray:
    """Grip-force set-point [N] for normalised levels (``u · max_force``).

    Examples
    --------
    >>> force_setpoint([0.0, 1.0]).tolist()
    [0.0, 10.0]
    """
    return proportional_command(level, config) * config.max_force

"""Two-site control: flexor closes, extensor opens, a co-contraction switches the grip.

The most common commercial myoelectric scheme: one electrode over the wrist
flexors and one over the extensors. The stronger site above its threshold
drives the hand, closing (flexor) or opening (extensor), at a speed proportional
to how far above the threshold it is. Contracting both quickly and together —
both cross ``cocontraction_threshold`` within ``cocontraction_window_s`` of
each other — switches to the next grip instead; the hand holds still until both
sites relax below ``threshold``, so the switch does not also move it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .level import IntentEvent

__all__ = ["TwoSiteConfig", "TwoSiteDecoding", "TwoSiteDecoder", "decode_two_site"]


@dataclass(frozen=True)
class TwoSiteConfig:
    """Thresholds and timing of the two-site decoder.

    Attributes
    ----------
    threshold : float
        Level a site must exceed to move the hand, 0 < t < 1.
    cocontraction_threshold : float
        Level both sites must reach for a switch, ≥ `threshold`.
    cocontraction_window_s : float
        Largest delay between the two sites' crossings that counts as a co-contraction [s].
    n_grips : int
        Grips cycled through by the switches.
    max_speed : float
        Closing/opening speed at full level [closure/s].
    """

    threshold: float = 0.15
    cocontraction_threshold: float = 0.4
    cocontraction_window_s: float = 0.15
    n_grips: int = 4
    max_speed: float = 2.0

    def __post_init__(self):
        if not 0 < self.threshold < 1:
            raise ValueError(f"threshold must lie in (0, 1), got {self.threshold}")
        if not self.threshold <= self.cocontraction_threshold < 1:
            raise ValueError(f"cocontraction_threshold must lie in [threshold, 1), got {self.cocontraction_threshold}")
        if not self.cocontraction_window_s > 0:
            raise ValueError(f"cocontraction_window_s must be positive, got {self.cocontraction_window_s}")
        if int(self.n_grips) < 1:
            raise ValueError(f"n_grips must be at least 1, got {self.n_grips}")
        if not self.max_speed > 0:
            raise ValueError(f"max_speed must be positive, got {self.max_speed}")


@dataclass
class TwoSiteDecoding:
    """Per-sample output of the two-site decoder.

    Attributes
    ----------
    velocity : (n,) ndarray
        Closing (+) or opening (−) speed command [closure/s].
    closure : (n,) ndarray
        Integrated closure, 0 open … 1 closed.
    grip : (n,) int ndarray
        Active grip, 1 … n_grips.
    events : list of IntentEvent
        ``kind="switch"`` with the new grip in ``band``.
    """

    velocity: np.ndarray
    closure: np.ndarray
    grip: np.ndarray
    events: list[IntentEvent] = field(default_factory=list)


class TwoSiteDecoder:
    """Streaming two-site decoder (flexor, extensor) → speed, closure, grip switches.

    Parameters
    ----------
    config : TwoSiteConfig
    sample_rate : float
        [Hz]
    start_time : float
        Time of the first sample [s].

    Examples
    --------
    >>> fs = 100.0
    >>> flex = np.r_[np.zeros(20), np.full(50, 0.6), np.zeros(30)]
    >>> ext = np.zeros(100)
    >>> d = TwoSiteDecoder(TwoSiteConfig(), fs).update(np.column_stack([flex, ext]))
    >>> float(d.closure[-1].round(6)), d.events                 # 0.5 s at 0.53 of full speed
    (0.529412, [])
    """

    def __init__(self, config: TwoSiteConfig, sample_rate: float, start_time: float = 0.0):
        if not sample_rate > 0:
            raise ValueError(f"sample_rate must be positive, got {sample_rate}")
        self.config = config
        self.sample_rate = float(sample_rate)
        self._window = int(round(config.cocontraction_window_s * sample_rate))
        self._index = int(round(start_time * sample_rate))
        self.closure = 0.0
        self.grip = 1
        self._crossed = [None, None]  # sample index at which each site last rose above the co-contraction level
        self._switched = False        # a switch happened; hold still until both sites relax

    def _step(self, flexor: float, extensor: float, events: list[IntentEvent]) -> float:
        cfg = self.config
        for k, value in enumerate((flexor, extensor)):
            if value >= cfg.cocontraction_threshold:
                if self._crossed[k] is None:
                    self._crossed[k] = self._index
            else:
                self._crossed[k] = None
        if self._switched:
            if flexor < cfg.threshold and extensor < cfg.threshold:
                self._switched = False
            return 0.0
        a, b = self._crossed
        if a is not None and b is not None and abs(a - b) <= self._window:
            self.grip = self.grip % cfg.n_grips + 1
            self._switched = True
            events.append(IntentEvent(self._index / self.sample_rate, "switch", self.grip))
            return 0.0
        span = 1.0 - cfg.threshold
        if flexor > cfg.threshold and flexor >= extensor:
            return cfg.max_speed * (flexor - cfg.threshold) / span
        if extensor > cfg.threshold:
            return -cfg.max_speed * (extensor - cfg.threshold) / span
        return 0.0

    def update(self, levels) -> TwoSiteDecoding:
        """Decode the next block of (flexor, extensor) levels, shape (m, 2)."""
        x = np.asarray(levels, dtype=float)
        if x.ndim != 2 or x.shape[1] != 2 or not np.all(np.isfinite(x)):
            raise ValueError(f"levels must be a finite (m, 2) array of flexor and extensor levels, got {x.shape}")
        m = x.shape[0]
        velocity, closure, grip = np.empty(m), np.empty(m), np.empty(m, dtype=int)
        events: list[IntentEvent] = []
        dt = 1.0 / self.sample_rate
        for i in range(m):
            velocity[i] = self._step(float(x[i, 0]), float(x[i, 1]), events)
            self.closure = min(1.0, max(0.0, self.closure + velocity[i] * dt))
            closure[i], grip[i] = self.closure, self.grip
            self._index += 1
        return TwoSiteDecoding(velocity, closure, grip, events)


def decode_two_site(levels, sample_rate: float, config: TwoSiteConfig | None = None,
                    start_time: float = 0.0) -> TwoSiteDecoding:
    """Offline form of :class:`TwoSiteDecoder` over a whole (n, 2) level signal."""
    return TwoSiteDecoder(config or TwoSiteConfig(), sample_rate, start_time).update(levels)

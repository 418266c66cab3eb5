"""The EMG signal chain: band-pass, mains notch, full-wave rectification, envelope.

The conditioning follows the usual surface-EMG practice the CDMIT trainer's
"etapa de acondicionamiento" stands for (seed 001, introduction): a band-pass
of 20–450 Hz keeps the EMG band and removes motion artefacts and electrode
drift below 20 Hz, a notch removes the mains hum, full-wave rectification and a
low-pass (or a moving RMS) give the amplitude envelope.

Two ways to run the same chain:

* :func:`envelope_offline` filters a whole recording in one call;
* :class:`EnvelopeStream` filters it block by block, keeping every filter's
  state (``sosfilt``/``lfilter`` ``zi``) between blocks, as a live system does.

Both start from a zero filter state, so for the same samples they give the
same envelope (to rounding, well below 1e-12 relative to the envelope). The
filters are causal on purpose: a zero-phase ``filtfilt`` would look into the
future and hide the latency that the decoders must live with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

__all__ = ["ChainConfig", "ChainFilters", "design_filters", "envelope_offline", "EnvelopeStream"]


@dataclass(frozen=True)
class ChainConfig:
    """Settings of the signal chain.

    Attributes
    ----------
    sample_rate : float
        Sampling rate of the recording [Hz].
    band : (float, float)
        Band-pass edges [Hz]; the upper edge must be below the Nyquist rate.
    band_order : int
        Order of the Butterworth band-pass prototype (the filter has twice it).
    mains_hz : float or None
        Mains frequency to notch out [Hz] (50 or 60); None for no notch.
    notch_quality : float
        Quality factor of the notch (centre frequency / -3 dB width).
    envelope : {"lowpass", "rms"}
        Low-pass of the rectified signal, or moving RMS over a window.
    envelope_cutoff_hz : float
        Cut-off of the envelope low-pass [Hz] (``envelope="lowpass"``).
    envelope_order : int
        Order of the Butterworth envelope low-pass.
    rms_window_s : float
        Window of the moving RMS [s] (``envelope="rms"``).
    """

    sample_rate: float
    band: tuple[float, float] = (20.0, 450.0)
    band_order: int = 4
    mains_hz: float | None = 50.0
    notch_quality: float = 30.0
    envelope: str = "lowpass"
    envelope_cutoff_hz: float = 3.0
    envelope_order: int = 2
    rms_window_s: float = 0.15

    def __post_init__(self):
        fs = self.sample_rate
        if not (np.isfinite(fs) and fs > 0):
            raise ValueError(f"sample_rate must be a positive number of Hz, got {fs}")
        low, high = self.band
        if not 0 < low < high < fs / 2:
            raise ValueError(f"band must satisfy 0 < low < high < sample_rate/2 = {fs / 2:g} Hz, got {self.band}")
        if self.mains_hz is not None and not 0 < self.mains_hz < fs / 2:
            raise ValueError(f"mains_hz must lie in (0, {fs / 2:g}) Hz or be None, got {self.mains_hz}")
        if self.envelope not in ("lowpass", "rms"):
            raise ValueError(f"envelope must be 'lowpass' or 'rms', got {self.envelope!r}")
        if not 0 < self.envelope_cutoff_hz < fs / 2:
            raise ValueError(f"envelope_cutoff_hz must lie in (0, {fs / 2:g}) Hz, got {self.envelope_cutoff_hz}")
        if round(self.rms_window_s * fs) < 1:
            raise ValueError(f"rms_window_s must span at least one sample, got {self.rms_window_s} s")
        for name in ("band_order", "envelope_order"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be a positive integer, got {getattr(self, name)}")


@dataclass(frozen=True)
class ChainFilters:
    """The designed filters of a chain.

    Attributes
    ----------
    conditioning_sos : (k, 6) ndarray
        Band-pass and notch as second-order sections.
    envelope_b, envelope_a : ndarray
        Envelope filter as a transfer function: the Butterworth low-pass, or
        the moving average of the squared signal (``a = [1]``).
    squared : bool
        True for the moving RMS: the filter averages x² and the root is taken after.
    """

    conditioning_sos: np.ndarray
    envelope_b: np.ndarray
    envelope_a: np.ndarray
    squared: bool


def design_filters(config: ChainConfig) -> ChainFilters:
    """Design the chain's filters.

    Parameters
    ----------
    config : ChainConfig

    Returns
    -------
    ChainFilters

    Examples
    --------
    >>> f = design_filters(ChainConfig(sample_rate=2000.0))
    >>> f.conditioning_sos.shape      # 4 band-pass sections + 1 notch section
    (5, 6)
    """
    fs = config.sample_rate
    sos = signal.butter(config.band_order, config.band, btype="bandpass", fs=fs, output="sos")
    if config.mains_hz is not None:
        b, a = signal.iirnotch(config.mains_hz, config.notch_quality, fs=fs)
        sos = np.vstack([sos, signal.tf2sos(b, a)])
    if config.envelope == "lowpass":
        b, a = signal.butter(config.envelope_order, config.envelope_cutoff_hz, fs=fs)
        return ChainFilters(sos, b, a, squared=False)
    window = int(round(config.rms_window_s * fs))
    return ChainFilters(sos, np.full(window, 1.0 / window), np.ones(1), squared=True)


def _as_samples(samples, name: str = "samples") -> np.ndarray:
    x = np.asarray(samples, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ValueError(f"{name} must have shape (n_samples,) or (n_samples, n_channels), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return x


def _finish(filtered: np.ndarray, squared: bool) -> np.ndarray:
    # A moving average of x² can dip a rounding error below zero.
    return np.sqrt(np.maximum(filtered, 0.0)) if squared else filtered


def envelope_offline(samples, config: ChainConfig) -> np.ndarray:
    """Envelope of a whole recording in one pass (causal, zero initial state).

    Parameters
    ----------
    samples : (n,) or (n, c) array_like
        Raw EMG [V or any unit]; columns are channels.
    config : ChainConfig

    Returns
    -------
    (n, c) ndarray
        Envelope, in the unit of `samples`.

    Raises
    ------
    ValueError
        If `samples` has the wrong shape or non-finite values.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> env = envelope_offline(rng.standard_normal(4000), ChainConfig(sample_rate=2000.0))
    >>> env.shape
    (4000, 1)
    """
    x = _as_samples(samples)
    f = design_filters(config)
    rectified = np.abs(signal.sosfilt(f.conditioning_sos, x, axis=0))
    if f.squared:
        rectified = rectified**2
    return _finish(signal.lfilter(f.envelope_b, f.envelope_a, rectified, axis=0), f.squared)


class EnvelopeStream:
    """The signal chain run block by block, with the filter states kept between blocks.

    Parameters
    ----------
    config : ChainConfig
    n_channels : int

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> x = rng.standard_normal((3000, 2))
    >>> config = ChainConfig(sample_rate=2000.0)
    >>> stream = EnvelopeStream(config, n_channels=2)
    >>> blocks = [stream.process(x[i:i + 128]) for i in range(0, 3000, 128)]
    >>> bool(np.allclose(np.vstack(blocks), envelope_offline(x, config), rtol=0, atol=1e-12))
    True
    """

    def __init__(self, config: ChainConfig, n_channels: int):
        if int(n_channels) < 1:
            raise ValueError(f"n_channels must be at least 1, got {n_channels}")
        self.config = config
        self.n_channels = int(n_channels)
        self.filters = design_filters(config)
        self.reset()

    def reset(self) -> None:
        """Forget the past: zero filter states, as at the start of a recording."""
        f, c = self.filters, self.n_channels
        self._sos_state = np.zeros((f.conditioning_sos.shape[0], 2, c))
        order = max(len(f.envelope_a), len(f.envelope_b)) - 1
        self._env_state = np.zeros((order, c))

    def process(self, block) -> np.ndarray:
        """Filter one block of samples and return its envelope.

        Parameters
        ----------
        block : (m,) or (m, c) array_like
            The next m samples (m may be 0); c must equal `n_channels`.

        Returns
        -------
        (m, c) ndarray
        """
        x = _as_samples(block, "block")
        if x.shape[1] != self.n_channels:
            raise ValueError(f"block must have {self.n_channels} channel(s), got shape {x.shape}")
        if x.shape[0] == 0:
            return np.zeros((0, self.n_channels))
        f = self.filters
        conditioned, self._sos_state = signal.sosfilt(f.conditioning_sos, x, axis=0, zi=self._sos_state)
        rectified = np.abs(conditioned)
        if f.squared:
            rectified = rectified**2
        if self._env_state.shape[0] == 0:  # a one-tap moving average has no state
            return _finish(f.envelope_b[0] * rectified, f.squared)
        smoothed, self._env_state = signal.lfilter(f.envelope_b, f.envelope_a, rectified, axis=0,
                                                   zi=self._env_state)
        return _finish(smoothed, f.squared)

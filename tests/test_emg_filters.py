"""EMG signal chain: streaming against offline, filter responses against closed forms, calibration."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbsim.emg import Calibration, ChainConfig, EnvelopeStream, envelope_offline
from limbsim.emg.synthetic import SyntheticConfig, synthesize_emg

FS = 2000.0


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), envelope=st.sampled_from(["lowpass", "rms"]),
       channels=st.integers(1, 3), max_block=st.integers(1, 700))
def test_streaming_equals_offline_for_any_block_split(seed, envelope, channels, max_block):
    rng = np.random.default_rng(seed)
    x = rng.standard_normal((6000, channels)) * rng.uniform(0.1, 3.0, channels)
    config = ChainConfig(sample_rate=FS, envelope=envelope)
    stream = EnvelopeStream(config, channels)
    cuts = np.cumsum(rng.integers(0, max_block + 1, 6000))  # zero-length blocks included
    cuts = np.r_[0, cuts[cuts < 6000], 6000]
    streamed = np.vstack([stream.process(x[a:b]) for a, b in zip(cuts[:-1], cuts[1:])])
    np.testing.assert_allclose(streamed, envelope_offline(x, config), rtol=0, atol=1e-12)


def test_reset_forgets_the_past():
    rng = np.random.default_rng(1)
    config = ChainConfig(sample_rate=FS)
    stream = EnvelopeStream(config, 1)
    stream.process(rng.standard_normal(3000))
    stream.reset()
    x = rng.standard_normal(2000)
    np.testing.assert_allclose(stream.process(x), envelope_offline(x, config), rtol=0, atol=1e-12)


def _steady_gain(freq, config):
    """Amplitude of the conditioned (band-pass + notch) unit sinusoid after the transient.

    Measured with the moving-RMS envelope: over whole periods the mean square of
    A·sin is A²/2 exactly, even when the sampling is synchronous with the sinusoid."""
    t = np.arange(int(4 * FS)) / FS
    env = envelope_offline(np.sin(2 * np.pi * freq * t), ChainConfig(**{**config.__dict__, "envelope": "rms"}))
    return np.sqrt(2 * np.mean(env[int(3 * FS):] ** 2))


def _closed_form_gain(freq, band=(20.0, 450.0), order=4, mains=50.0, quality=30.0):
    """Butterworth band-pass through the bilinear transform, |H| = 1/√(1 + Ω^2N) with
    Ω = (w² − w1·w2)/(w·(w2 − w1)), w = tan(πf/fs); times the second-order notch
    b = g[1, −2cos ω0, 1], a = [1, −2g cos ω0, 2g − 1], g = 1/(1 + tan(ω0/(2Q)))."""
    w = np.tan(np.pi * freq / FS)
    w1, w2 = (np.tan(np.pi * f / FS) for f in band)
    omega = (w**2 - w1 * w2) / (w * (w2 - w1))
    band_gain = 1 / np.sqrt(1 + omega ** (2 * order))
    w0 = 2 * np.pi * mains / FS
    g = 1 / (1 + np.tan(w0 / quality / 2))
    z = np.exp(-1j * 2 * np.pi * freq / FS)
    notch = g * (1 - 2 * np.cos(w0) * z + z**2) / (1 - 2 * g * np.cos(w0) * z + (2 * g - 1) * z**2)
    return band_gain * abs(notch)


@pytest.mark.parametrize("freq", [5.0, 12.0, 20.0, 48.0, 50.0, 100.0, 250.0, 450.0, 700.0])
def test_band_pass_and_notch_gain_match_closed_form(freq):
    expected = _closed_form_gain(freq)
    assert abs(_steady_gain(freq, ChainConfig(sample_rate=FS)) - expected) <= 0.01 * expected + 1e-4


def test_rms_envelope_of_a_sinusoid_is_amplitude_over_root_two():
    t = np.arange(int(3 * FS)) / FS
    env = envelope_offline(1.7 * np.sin(2 * np.pi * 120 * t), ChainConfig(sample_rate=FS, envelope="rms"))
    np.testing.assert_allclose(env[int(2 * FS):], 1.7 / np.sqrt(2), rtol=2e-3)


@pytest.mark.parametrize("kwargs, name", [({"band": (20.0, 1500.0)}, "band"), ({"mains_hz": 1200.0}, "mains_hz"),
                                          ({"envelope": "hilbert"}, "envelope"), ({"sample_rate": -1.0}, "sample_rate"),
                                          ({"rms_window_s": 1e-6}, "rms_window_s")])
def test_bad_chain_settings_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ChainConfig(**{"sample_rate": FS, **kwargs})


def test_stream_rejects_wrong_channel_count():
    with pytest.raises(ValueError, match="channel"):
        EnvelopeStream(ChainConfig(sample_rate=FS), 2).process(np.zeros((10, 3)))


@pytest.mark.parametrize("activation", [0.25, 0.5, 0.8])
def test_power_domain_normalisation_recovers_the_activation_in_noise(activation):
    """EMG = a·carrier + noise at 10 dB: the normalised level estimates a (Hogan & Mann model)."""
    cfg = SyntheticConfig(snr_db=10.0, mains_amplitude=0.0, artefact_rate_hz=0.0)
    n = int(6 * FS)
    a = np.r_[np.zeros(n), np.ones(n), np.full(n, activation)]
    env = envelope_offline(synthesize_emg(a, cfg, np.random.default_rng(3)), ChainConfig(sample_rate=FS))
    cal = Calibration.from_segments(env, FS, (1.0, 6.0), (7.0, 12.0))
    level = cal.normalise(env)[int(13 * FS):, 0]
    assert abs(level.mean() - activation) < 0.05 * activation + 0.01


def test_calibration_errors_name_the_problem():
    env = np.ones((1000, 1))
    with pytest.raises(ValueError, match="not above its rest"):
        Calibration.from_segments(env, 100.0, (0, 2), (3, 5))
    with pytest.raises(ValueError, match="mvc_s"):
        Calibration.from_segments(env, 100.0, (0, 2), (8, 12))
    with pytest.raises(ValueError, match="rest_s"):
        Calibration.from_segments(env, 100.0, "soon", (3, 5))

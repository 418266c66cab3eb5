"""EMG recordings: CSV/WAV round trips, and malformed files reported with file and line."""

import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from limbsim.cli.main import app
from limbsim.emg import Recording, RecordingError, RecordingWarning, read_recording, write_csv, write_wav


def _recording(n=500, channels=2, seed=0):
    rng = np.random.default_rng(seed)
    intent = np.repeat([0, 2, -1, 0], n // 4)
    return Recording(rng.standard_normal((n, channels)) * 1e-3, 1000.0, [f"emg{k}" for k in range(channels)],
                     intent, {"rest_s": "0.0, 0.1", "mvc_s": "0.2, 0.3"})


def test_csv_round_trip(tmp_path):
    rec = _recording()
    back = read_recording(write_csv(tmp_path / "r.csv", rec))
    np.testing.assert_allclose(back.samples, rec.samples, rtol=1e-8)
    assert back.sample_rate == rec.sample_rate and back.channel_names == rec.channel_names
    np.testing.assert_array_equal(back.intent, rec.intent)
    assert back.window("rest_s") == (0.0, 0.1) and back.window("mvc_s") == (0.2, 0.3)


def test_wav_round_trip_within_quantisation(tmp_path):
    rec = _recording(channels=3)
    scale = 1.25 * np.abs(rec.samples).max()
    back = read_recording(write_wav(tmp_path / "r.wav", rec))
    assert back.sample_rate == 1000.0 and back.samples.shape == rec.samples.shape
    # 16-bit: ±1 maps to ±32768, our scale to 32767
    np.testing.assert_allclose(back.samples * 32768 / 32767 * scale, rec.samples, atol=scale / 32767)


def _write(tmp_path, text, name="bad.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, pattern", [
    ("# sample_rate_hz = 1000\na,b\n1,2\n3\n", r"bad\.csv, line 4: expected 2 columns \(a, b\), got 1"),
    ("# sample_rate_hz = 1000\na,b\n1,2\n3,x1\n", r"bad\.csv, line 4, column 'b': 'x1' is not a number"),
    ("a,b\n1,2\n", r"bad\.csv: missing sample rate.*line 1"),
    ("# sample_rate_hz = fast\na\n1\n", r"bad\.csv: sample_rate_hz = 'fast' is not a positive number"),
    ("# sample_rate_hz = 1000\n1,2\n3,4\n", r"bad\.csv, line 2: expected a header of column names"),
    ("# sample_rate_hz = 1000\na,b\n0,1\n0,2\n0,3\n", r"bad\.csv: channel 'a' is flat .*line 3 to line 5"),
    ("# sample_rate_hz = 1000\na\n", r"bad\.csv: the header \(line 2\) is followed by no samples"),
    ("# sample_rate_hz = 1000\na\n1\nnan\n", r"bad\.csv, line 4: NaN or infinite"),
])
def test_malformed_csv_errors_name_file_and_line(tmp_path, text, pattern):
    with pytest.raises(RecordingError, match=pattern):
        read_recording(_write(tmp_path, text))


def test_clipped_channel_warns_with_the_line(tmp_path):
    rng = np.random.default_rng(2)
    x = rng.standard_normal(200)
    x[50:60] = 5.0  # flat-topped at the extreme
    text = "# sample_rate_hz = 1000\nemg\n" + "\n".join(f"{v:.6f}" for v in x) + "\n"
    with pytest.warns(RecordingWarning, match=r"bad\.csv, line 53: channel 'emg' looks clipped \(10 samples"):
        read_recording(_write(tmp_path, text))


def test_unclipped_signal_does_not_warn(tmp_path):
    rec = _recording()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RecordingWarning)
        read_recording(write_csv(tmp_path / "ok.csv", rec))


def test_clipped_wav_warns_with_the_sample(tmp_path):
    rec = _recording(channels=1)
    path = write_wav(tmp_path / "clip.wav", rec, full_scale=0.5 * np.abs(rec.samples).max())
    with pytest.warns(RecordingWarning, match=r"clip\.wav, sample \d+: channel 'ch0' looks clipped"):
        read_recording(path)


def test_unknown_format_and_missing_file(tmp_path):
    with pytest.raises(RecordingError, match=r"x\.txt: unknown recording format"):
        read_recording(_write(tmp_path, "1", "x.txt"))
    with pytest.raises(FileNotFoundError, match="no such recording"):
        read_recording(tmp_path / "none.csv")
    with pytest.raises(RecordingError, match="not a readable WAV"):
        read_recording(_write(tmp_path, "not a wav", "bad.wav"))


def test_non_utf8_csv_names_the_file(tmp_path):
    path = tmp_path / "binary.csv"
    path.write_bytes(b"# sample_rate_hz = 1000\nemg\n\xff\xfe\n")
    with pytest.raises(RecordingError, match=r"binary\.csv: not UTF-8 text"):
        read_recording(path)


def test_cli_reports_malformed_file_without_traceback(tmp_path):
    path = _write(tmp_path, "# sample_rate_hz = 1000\na,b\n1,2\n3\n")
    result = CliRunner().invoke(app, ["emg", "train", "--input", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "bad.csv, line 4" in result.output and "Traceback" not in result.output


def test_windows_parse_the_same_from_options_and_metadata(tmp_path):
    from limbsim.emg.recording import parse_window

    assert parse_window(" 0.5, 2.5", "--rest") == (0.5, 2.5)
    with pytest.raises(RecordingError, match=r"--mvc: expected START,STOP in seconds, got '1'"):
        parse_window("1", "--mvc")
    recording = read_recording(_write(tmp_path, "# sample_rate_hz = 1000\n# rest_s = 0.5\nemg\n0.1\n-0.2\n0.3\n"))
    with pytest.raises(RecordingError, match=r"bad\.csv: metadata rest_s: .*got '0\.5'"):
        recording.window("rest_s")
    result = CliRunner().invoke(app, ["emg", "train", "--synthetic", "1", "--rest", "a,b", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "--rest: expected START,STOP in seconds, got 'a,b'" in result.output

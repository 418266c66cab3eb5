"""The bench-data file format: what a bench records, as CSV or NPZ (docs/identification.md).

Columns (CSV header names, NPZ array names), one row per sample at a uniform rate:

- ``t`` — time [s];
- per joint j, in the robot's joint order, either ``counts_<joint>`` (motor-side encoder
  counts, integers) or ``q_<joint>`` (joint angles [rad]) — one kind for every joint;
- per joint, ``current_<joint>`` — motor current [A].

The gear ratios, encoder resolution, torque constants and delay that turn these into joint
angles and torques are the bench's (its TOML file, :class:`.bench.BenchConfig`). NPZ arrays
are 1-D, one per column. Values are written with 17 significant digits, so a round trip gives
back the same floats and the same estimates.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..io import atomic_path
from .bench import BenchFileError, BenchRecording

__all__ = ["write_recording", "read_recording"]


def _columns(recording: BenchRecording, joints: list[str]) -> dict[str, np.ndarray]:
    cols = {"t": np.asarray(recording.t, float)}
    if recording.counts is not None:
        cols.update({f"counts_{j}": recording.counts[:, k] for k, j in enumerate(joints)})
    else:
        cols.update({f"q_{j}": np.asarray(recording.angles, float)[:, k] for k, j in enumerate(joints)})
    cols.update({f"current_{j}": np.asarray(recording.current, float)[:, k] for k, j in enumerate(joints)})
    return cols


def write_recording(path, recording: BenchRecording, joints: list[str]) -> Path:
    """Write a recording as CSV or NPZ (by the suffix), atomically.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> rec = BenchRecording(np.array([0.0, 0.001, 0.002]), np.array([[0.5], [0.25], [0.0]]),
    ...                      counts=np.array([[3], [4], [5]]))
    >>> p = write_recording(pathlib.Path(tempfile.mkdtemp()) / "run.csv", rec, ["mcp"])
    >>> p.read_text().splitlines()[0]
    't,counts_mcp,current_mcp'
    >>> read_recording(p, ["mcp"]).counts[:, 0].tolist()
    [3, 4, 5]
    """
    path = Path(path)
    cols = _columns(recording, joints)
    with atomic_path(path) as tmp:
        if path.suffix == ".npz":
            with open(tmp, "wb") as fh:
                np.savez(fh, **cols)
        elif path.suffix == ".csv":
            lines = [",".join(cols)]
            integer = {k for k in cols if k.startswith("counts_")}
            for row in range(len(recording.t)):
                lines.append(",".join(str(int(cols[k][row])) if k in integer else repr(float(cols[k][row]))
                                      for k in cols))
            tmp.write_text("\n".join(lines) + "\n")
        else:
            raise ValueError(f"bench data file {path}: suffix must be .csv or .npz, got {path.suffix!r}")
    return path


def _load(path: Path) -> dict[str, np.ndarray]:
    if path.suffix == ".npz":
        with np.load(path, allow_pickle=False) as data:
            return {k: np.asarray(data[k]) for k in data.files}
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if not header:
            raise BenchFileError(path, ["empty file: no header row"])
        header = [h.strip() for h in header]
        body = [row for row in reader if row]
    cols = {}
    for k, name in enumerate(header):
        cells = []
        for line, row in enumerate(body, start=2):
            try:
                cells.append(row[k])
            except IndexError:
                raise BenchFileError(path, [f"line {line}: no value in column {name!r}"]) from None
        cols[name] = np.array(cells, dtype=object)
    return cols


def _numbers(path, name: str, raw: np.ndarray, integer: bool = False) -> np.ndarray:
    try:
        values = np.array([int(v) if integer else float(v) for v in raw.tolist()])
    except (TypeError, ValueError):
        bad = next(v for v in raw.tolist() if not _parses(v, integer))
        kind = "an integer" if integer else "a number"
        raise BenchFileError(path, [f"column {name!r}: {bad!r} is not {kind}"]) from None
    if raw.ndim != 1:
        raise BenchFileError(path, [f"column {name!r} must be one-dimensional, got shape {raw.shape}"])
    if not integer and not np.all(np.isfinite(values)):
        raise BenchFileError(path, [f"column {name!r} has a NaN or infinite value"])
    return values.astype(np.int64) if integer else values.astype(float)


def _parses(value, integer: bool) -> bool:
    try:
        int(value) if integer else float(value)
        return True
    except (TypeError, ValueError):
        return False


def read_recording(path, joints: list[str]) -> BenchRecording:
    """Read a CSV or NPZ recording for a robot with these joints.

    Raises
    ------
    BenchFileError
        Naming the file and the column: a missing or unknown column, counts and angles mixed,
        a cell that is not a number, non-uniform or non-increasing times.
    """
    path = Path(path)
    if path.suffix not in (".csv", ".npz"):
        raise BenchFileError(path, [f"suffix must be .csv or .npz, got {path.suffix!r}"])
    try:
        cols = _load(path)
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        if isinstance(exc, BenchFileError):
            raise
        raise BenchFileError(path, [f"cannot read: {exc}"]) from None
    has_counts = [f"counts_{j}" in cols for j in joints]
    kind = "counts" if any(has_counts) else "q"
    expected = ["t"] + [f"{kind}_{j}" for j in joints] + [f"current_{j}" for j in joints]
    missing = [c for c in expected if c not in cols]
    unknown = [c for c in cols if c not in expected]
    problems = [f"missing column {c!r}" for c in missing] + [f"unknown column {c!r}" for c in unknown]
    if problems:
        problems.append(f"columns are t, then counts_<joint> or q_<joint>, then current_<joint> for joints {joints}")
        raise BenchFileError(path, problems)
    lengths = {c: len(cols[c]) for c in expected}
    short = [c for c in expected if lengths[c] != lengths["t"]]
    if short:
        raise BenchFileError(path, [f"column {c!r} has {lengths[c]} values, column 't' has {lengths['t']}" for c in short])
    t = _numbers(path, "t", cols["t"])
    step = np.diff(t)
    if t.size < 3 or np.any(step <= 0) or np.ptp(step) > 1e-6 * step.mean():
        raise BenchFileError(path, ["column 't' must hold at least 3 increasing, uniformly spaced times"])
    position = np.column_stack([_numbers(path, f"{kind}_{j}", cols[f"{kind}_{j}"], kind == "counts") for j in joints])
    current = np.column_stack([_numbers(path, f"current_{j}", cols[f"current_{j}"]) for j in joints])
    if kind == "counts":
        return BenchRecording(t, current, counts=position)
    return BenchRecording(t, current, angles=position)

"""One bench recording through the whole pipeline: processing, OLS, WLS, IDIM-IV, consistent fit.

The same function serves a simulated recording (in memory) and a user's file
(:mod:`.bench_file`), so both give the same estimates from the same samples.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..dynamics.base_parameters import BaseParameters, standard_parameters
from ..dynamics.identification import Estimate, FourierExcitation
from ..io import atomic_write_text
from .bench import BenchConfig, BenchFileError, BenchRecording
from .consistent import consistent_fit
from .estimators import IVResult, idim_iv, ordinary_least_squares, rows_of_states, weighted_least_squares
from .processing import Processing, processing_for, torques

__all__ = ["BenchIdentification", "identify_recording", "write_excitation", "read_excitation"]


@dataclass(frozen=True)
class BenchIdentification:
    """Estimates from one recording.

    Attributes
    ----------
    estimates : dict of str -> Estimate
        ``"OLS"``, ``"WLS"``, and ``"IDIM-IV"`` / ``"consistent"`` when computed.
    iv : IVResult or None
    processing : Processing
    rows : int
        Equations used.
    """

    estimates: dict[str, Estimate]
    iv: IVResult | None
    processing: Processing
    rows: int


def identify_recording(robot, base: BaseParameters, recording: BenchRecording, config: BenchConfig,
                       excitation: FourierExcitation, base_rigid: BaseParameters | None = None,
                       prior_scale: float = 1.3, iv: bool = True) -> BenchIdentification:
    """Identify `robot` from a recording of a bench that tracked `excitation`.

    Parameters
    ----------
    robot : Robot
    base : BaseParameters
        With friction.
    recording : BenchRecording
    config : BenchConfig
        Its rate, gears, torque constants and delay interpret the record; its controller
        and gains are IDIM-IV's simulation.
    excitation : FourierExcitation
        The reference the bench's controller tracked (its bandwidth sets the filters).
    base_rigid : BaseParameters, optional
        Without friction: also the consistent fit of IDIM-IV's (or WLS's) estimate.
    prior_scale : float
        The consistent fit's prior, the description's inertial parameters times this.
    iv : bool
        Run IDIM-IV.

    Raises
    ------
    BenchFileError
        When the recording has another number of joints than the robot, or another rate than the bench.
    """
    n = recording.current.shape[1]
    if n != robot.n:
        raise BenchFileError(config.source, [f"the recording has {n} joints, robot {robot.name!r} has {robot.n}"])
    step = float(np.mean(np.diff(recording.t)))
    if abs(step * config.rate - 1) > 1e-6:
        raise BenchFileError(config.source, [f"rate = {config.rate} Hz, but the recording's column 't' is "
                                             f"sampled every {step:.6g} s"])
    processing = processing_for(excitation, config.rate)
    rows = rows_of_states(robot, base, recording.joint_angles(config), config.rate, processing,
                          torques(recording, config))
    estimates = {"OLS": ordinary_least_squares(rows), "WLS": weighted_least_squares(rows)}
    result = idim_iv(robot, base, excitation, config, processing, rows, estimates["WLS"]) if iv else None
    if result is not None:
        estimates["IDIM-IV"] = result.estimate
    if base_rigid is not None:
        source = estimates.get("IDIM-IV", estimates["WLS"])
        values, _ = consistent_fit(base, base_rigid, source, prior_scale * standard_parameters(robot, friction=False))
        estimates["consistent"] = replace(source, values=values)
    return BenchIdentification(estimates, result, processing, int(rows.keep.sum()))


def write_excitation(path, excitation: FourierExcitation) -> Path:
    """Save an excitation's coefficients as JSON (what IDIM-IV needs to re-run the reference)."""
    data = {k: np.asarray(getattr(excitation, k)).tolist() for k in ("a", "b", "center", "half_range")}
    data["frequency"] = float(excitation.frequency)
    return atomic_write_text(path, json.dumps(data, indent=1) + "\n")


def read_excitation(path, n: int) -> FourierExcitation:
    """Read :func:`write_excitation`'s JSON; BenchFileError naming the field."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise BenchFileError(path, [f"cannot read: {exc}"]) from None
    problems = []
    fields = {}
    for key, shape in (("a", 2), ("b", 2), ("center", 1), ("half_range", 1)):
        try:
            value = np.asarray(data[key], float)
        except (KeyError, TypeError, ValueError):
            problems.append(f"field {key!r} missing or not numbers")
            continue
        if value.ndim != shape or value.shape[0] != n or not np.all(np.isfinite(value)):
            problems.append(f"field {key!r} must be finite with {n} rows, got shape {value.shape}")
        fields[key] = value
    frequency = data.get("frequency") if isinstance(data, dict) else None
    if not isinstance(frequency, (int, float)) or not frequency > 0:
        problems.append(f"field 'frequency' must be a number > 0, got {frequency!r}")
    if problems:
        raise BenchFileError(path, problems)
    return FourierExcitation(fields["a"], fields["b"], fields["center"], fields["half_range"], float(frequency))

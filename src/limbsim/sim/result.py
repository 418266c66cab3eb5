"""The log of a closed-loop run: time, states, references, torques; saved as CSV or NPZ."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import atomic_path

__all__ = ["SimulationResult", "SimulationDiverged"]

_ARRAYS = ("t", "q", "qd", "q_ref", "qd_ref", "qdd_ref", "tau")
_NPZ_KEYS = _ARRAYS + ("robot", "joint_names", "meta")
#: Column blocks of the CSV, one column per joint each; the last (error) is derived and not read back.
_CSV_BLOCKS = ("q", "qd", "q_ref", "qd_ref", "qdd_ref", "tau", "error")


@dataclass
class SimulationResult:
    """Samples of a closed-loop run, one row per logged time.

    Attributes
    ----------
    robot : str
        The plant's name.
    joint_names : list of str
    t : (m,) ndarray
        Sample times [s].
    q, qd : (m, n) ndarray
        Plant joint positions [rad] and velocities [rad/s].
    q_ref, qd_ref, qdd_ref : (m, n) ndarray
        The reference after set-point limiting.
    tau : (m, n) ndarray
        Controller torque applied from each sample on [N·m].
    meta : dict
        Run settings (controller, rate, integrator, limited joints, …); JSON-serialisable.
    """

    robot: str
    joint_names: list[str]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def error(self) -> np.ndarray:
        """Tracking error ``q_ref − q``; (m, n) [rad]."""
        return self.q_ref - self.q

    def max_abs_error(self) -> np.ndarray:
        """Largest |error| of each joint over the run; (n,) [rad]."""
        return np.max(np.abs(self.error), axis=0) if len(self.t) else np.full(len(self.joint_names), np.nan)

    def rms_error(self) -> np.ndarray:
        """Root-mean-square error of each joint over the samples; (n,) [rad]."""
        return np.sqrt(np.mean(self.error**2, axis=0)) if len(self.t) else np.full(len(self.joint_names), np.nan)

    def peak_torque(self) -> np.ndarray:
        """Largest |τ| of each joint; (n,) [N·m]."""
        return np.max(np.abs(self.tau), axis=0) if len(self.t) else np.full(len(self.joint_names), np.nan)

    def save_npz(self, path: str | Path, **extra: np.ndarray) -> Path:
        """Write every array and the metadata to a compressed ``.npz`` (atomically).

        Parameters
        ----------
        path : str or Path
        **extra : array_like
            More arrays stored beside the result's (a MuJoCo record's ``qpos``);
            :meth:`load_npz` ignores them.
        """
        clash = sorted(set(extra) & set(_NPZ_KEYS))
        if clash:
            raise ValueError(f"extra: {', '.join(clash)} would overwrite the result's own arrays")
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez_compressed(fh, **{k: getattr(self, k) for k in _ARRAYS}, robot=self.robot,
                                    joint_names=np.array(self.joint_names), meta=json.dumps(self.meta), **extra)
        return Path(path)

    @classmethod
    def load_npz(cls, path: str | Path) -> "SimulationResult":
        """Read a result written by :meth:`save_npz`.

        Raises
        ------
        ValueError
            If the file lacks one of the result's arrays, naming the file and them.
        """
        with np.load(path, allow_pickle=False) as z:
            missing = [k for k in _NPZ_KEYS if k not in z]
            if missing:
                raise ValueError(f"{Path(path).name}: not a limbsim result (missing {', '.join(missing)})")
            return cls(robot=str(z["robot"]), joint_names=[str(s) for s in z["joint_names"]],
                       meta=json.loads(str(z["meta"])), **{k: z[k] for k in _ARRAYS})

    def save_csv(self, path: str | Path) -> Path:
        """Write a CSV: ``t`` then per joint q, qd, q_ref, qd_ref, qdd_ref, tau, error (SI units)."""
        columns = [self.t[:, None]]
        header = ["t"]
        for name, arr in zip(_CSV_BLOCKS, (self.q, self.qd, self.q_ref, self.qd_ref, self.qdd_ref, self.tau,
                                           self.error)):
            columns.append(arr)
            header += [f"{name}_{j}" for j in self.joint_names]
        with atomic_path(path) as tmp:
            np.savetxt(tmp, np.hstack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.10e")
        return Path(path)

    @classmethod
    def load_csv(cls, path: str | Path, robot: str = "") -> "SimulationResult":
        """Read a result written by :meth:`save_csv` (ten significant digits; no metadata).

        Parameters
        ----------
        path : str or Path
        robot : str
            The plant's name, which the CSV does not store.

        Raises
        ------
        ValueError
            If the header is not ``t`` and the seven per-joint blocks of :meth:`save_csv`,
            naming the file and the first column that does not fit.
        """
        path = Path(path)
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().strip().split(",")
            width = len(header)
            n = (width - 1) // len(_CSV_BLOCKS)
            if header[0] != "t" or n < 1 or width != 1 + n * len(_CSV_BLOCKS) \
                    or not all(h.startswith("q_") for h in header[1:1 + n]):
                raise ValueError(f"{path.name}: not a limbsim result CSV (header: t, then q_<joint>, qd_<joint>, "
                                 f"q_ref_<joint>, qd_ref_<joint>, qdd_ref_<joint>, tau_<joint>, error_<joint>)")
            joints = [h[2:] for h in header[1:1 + n]]
            expected = ["t"] + [f"{block}_{j}" for block in _CSV_BLOCKS for j in joints]
            wrong = next((i for i, (h, e) in enumerate(zip(header, expected)) if h != e), None)
            if wrong is not None:
                raise ValueError(f"{path.name}: column {wrong + 1} is {header[wrong]!r}, expected {expected[wrong]!r}")
            table = np.loadtxt(fh, delimiter=",", ndmin=2).reshape(-1, width)
        blocks = {name: table[:, 1 + k * n:1 + (k + 1) * n] for k, name in enumerate(_CSV_BLOCKS[:-1])}
        return cls(robot=robot, joint_names=joints, t=table[:, 0], **blocks)


class SimulationDiverged(RuntimeError):
    """A closed-loop run stopped because the state blew up (NaN, or a joint too fast).

    Attributes
    ----------
    result : SimulationResult
        Everything logged up to the last sample before the divergence; save it
        with :meth:`SimulationResult.save_npz` or ``save_csv`` to inspect it.
    time : float
        Simulated time at which divergence was detected [s].
    """

    def __init__(self, message: str, result: SimulationResult, time: float):
        super().__init__(message)
        self.result = result
        self.time = time

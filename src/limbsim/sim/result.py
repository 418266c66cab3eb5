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
        """Read a result written by :meth:`save_npz`."""
        with np.load(path, allow_pickle=False) as z:
            return cls(robot=str(z["robot"]), joint_names=[str(s) for s in z["joint_names"]],
                       meta=json.loads(str(z["meta"])), **{k: z[k] for k in _ARRAYS})

    def save_csv(self, path: str | Path) -> Path:
        """Write a CSV: ``t`` then per joint q, qd, q_ref, qd_ref, qdd_ref, tau, error (SI units)."""
        columns = [self.t[:, None]]
        header = ["t"]
        for name, arr in (("q", self.q), ("qd", self.qd), ("q_ref", self.q_ref), ("qd_ref", self.qd_ref),
                          ("qdd_ref", self.qdd_ref), ("tau", self.tau), ("error", self.error)):
            columns.append(arr)
            header += [f"{name}_{j}" for j in self.joint_names]
        with atomic_path(path) as tmp:
            np.savetxt(tmp, np.hstack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.10e")
        return Path(path)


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

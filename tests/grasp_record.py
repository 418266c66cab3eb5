"""Reading the record of a `limbsim grasp` run (``grasp_mujoco.npz``) the way the grasp tests judge it."""

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class GraspRecord:
    """Times, the object's and the carriage's (mount's) poses, and the phases of one MuJoCo grasp."""

    t: np.ndarray
    obj: np.ndarray
    mount: np.ndarray
    phases: dict

    @classmethod
    def read(cls, folder: Path) -> "GraspRecord":
        with np.load(Path(folder) / "grasp_mujoco.npz", allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            t, obj, mount = z["t"], z["body_object"], z["body_mount"]
        return cls(t, obj, mount, {name: (start, end) for name, start, end in meta["phases"]})

    def between(self, start: float, stop: float) -> np.ndarray:
        return (self.t >= start) & (self.t <= stop)

    def slip(self, start: float, stop: float) -> float:
        """Largest motion of the object in the carriage's frame over [start, stop] [m]: the carriage only
        slides, so its frame's axes are fixed and the difference of positions is the motion in the hand."""
        window = self.between(start, stop)
        rel = self.obj[window, :3] - self.mount[window, :3]
        return float(np.linalg.norm(rel - rel[0], axis=1).max())

    def lowest_lift(self, start: float, stop: float) -> float:
        """Lowest height of the object over [start, stop] above where it stood [m]."""
        return float(self.obj[self.between(start, stop), 2].min() - self.obj[0, 2])

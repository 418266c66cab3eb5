"""`Robot`: a description compiled to Pinocchio, with the model/data split kept.

The Pinocchio ``model`` is the immutable description of the rigid bodies; the
``data`` holds scratch buffers that every call reuses, so hot loops do not
allocate more than the arrays they return. A Robot is therefore not thread-safe:
give each thread its own with :meth:`Robot.copy`.

Every method works in *actuated* coordinates q_a (n of them). A robot with coupled
joints (``coupling`` in the description, :mod:`limbsim.models.coupling`) has
fewer actuated coordinates than joints: its full configuration is
``q = G q_a + q₀`` (:meth:`Robot.full_configuration`), ``model`` is the Pinocchio
model with the followers as mimic joints (its q is q_a) and ``full_model`` the one
with every joint free. Without coupling, G = I, ``model is full_model`` and
nothing changes.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .dynamics.batch import BatchDynamics
from .dynamics.rigid_body import RigidBodyDynamics
from .kinematics.forward import ForwardKinematics
from .kinematics.inverse import InverseKinematics
from ._checks import checked_vector
from .models.coupling import coupling_map
from .models.description import BASE, RobotDescription, read_description
from .models.pinocchio_model import build_actuated_model, build_pinocchio_model
from .models.importer import IMPORT_SUFFIXES, import_robot

__all__ = ["Robot", "load", "shipped_robots"]

_DATA = Path(__file__).parent / "models" / "data"


def shipped_robots() -> list[str]:
    """Names of the robots shipped with limbsim (``hand9``, ``arm15``, …)."""
    return sorted(p.stem for p in _DATA.glob("*.toml"))


def load(name_or_path: str | Path) -> "Robot":
    """Load a shipped robot by name or a description file by path.

    Parameters
    ----------
    name_or_path : str or Path
        ``"hand9"``, ``"arm15"``, a path to a ``.toml`` description, or a URDF (``.urdf``) or MJCF
        (``.xml``) file, imported by :func:`limbsim.models.importer.import_robot` (``docs/import.md``).

    Returns
    -------
    Robot

    Raises
    ------
    ModelFileError
        If the file is not a valid description (every problem is listed).
    FileNotFoundError
        If it is neither a shipped robot nor an existing file.
    IsADirectoryError
        If it names a directory.

    Examples
    --------
    >>> import limbsim
    >>> hand = limbsim.load("hand9")
    >>> hand.n, hand.joint_names[:3]
    (9, ['middle_mcp', 'middle_pip', 'middle_dip'])
    """
    path = Path(name_or_path)
    if not path.suffix and str(name_or_path) in shipped_robots():
        path = _DATA / f"{name_or_path}.toml"
    if path.is_dir():
        raise IsADirectoryError(f"{name_or_path!s}: is a directory, not a description file")
    if not path.is_file():
        raise FileNotFoundError(
            f"{name_or_path!s}: neither a shipped robot ({', '.join(shipped_robots())}) nor an existing file"
        )
    if path.suffix.lower() in IMPORT_SUFFIXES:
        return Robot(import_robot(path))
    return Robot(read_description(path))


class Robot(ForwardKinematics, InverseKinematics, RigidBodyDynamics, BatchDynamics):
    """A robot prosthesis: its description, its Pinocchio model and data.

    Parameters
    ----------
    description : RobotDescription

    Attributes
    ----------
    description : RobotDescription
    model, data : pinocchio.Model, pinocchio.Data
        In actuated coordinates (coupled joints are mimic joints).
    full_model, full_data : pinocchio.Model, pinocchio.Data
        Every joint free (``model``, ``data`` themselves when nothing is coupled).
    n : int
        Actuated degrees of freedom: the length of every q, q̇, τ the methods take.
    n_full : int
        Joints, coupled ones included (``n_full > n`` for an underactuated robot).
    is_coupled : bool
    coupling_matrix : (n_full, n) ndarray
        G of ``q = G q_a + q₀``; the identity without coupling.
    coupling_offset : (n_full,) ndarray
        q₀ [rad or m].
    joint_names, frame_names : list of str
        The actuated joints (order of q_a); every frame.
    full_joint_names : list of str
        Every joint (order of the full q).
    q_min, q_max : (n,) ndarray
        Joint limits of the actuated joints [rad or m].
    q_zero : (n,) ndarray
        The zero configuration (all joint variables 0).
    viscous, coulomb : (n,) ndarray
        Friction coefficients Fv, Fs.
    has_friction : bool
        True when any Fv or Fs is non-zero.
    has_inertia : bool
        False for a kinematic description (no mass, inertia or rotor anywhere), which
        has no forward dynamics.
    rotor_inertia : (n,) ndarray
        Actuator inertias Ia [kg·m²].
    """

    def __init__(self, description: RobotDescription):
        self.description = description
        self.full_model = build_pinocchio_model(description)
        self.model = build_actuated_model(description, self.full_model)
        self.data = self.model.createData()
        self.full_data = self.data if self.model is self.full_model else self.full_model.createData()
        cmap = coupling_map(description)
        self.is_coupled = cmap.coupled
        self.coupling_matrix, self.coupling_offset = cmap.G, cmap.offset
        self.n_full = len(description.joints)
        self.full_joint_names = [f.name for f in description.joints]
        joints = [description.joints[i] for i in cmap.actuated]
        self.n = len(joints)
        self.joint_names = [f.name for f in joints]
        self.frame_names = [BASE] + [f.name for f in description.frames]
        self.q_min = np.array([f.lower for f in joints])
        self.q_max = np.array([f.upper for f in joints])
        self.q_zero = np.zeros(self.n)
        self.viscous = np.array([f.viscous for f in joints])
        self.coulomb = np.array([f.coulomb for f in joints])
        self.rotor_inertia = np.array([f.rotor_inertia for f in joints])
        # One pass over the model's frames (getFrameId per name would be quadratic); the first frame of a
        # name wins, as in getFrameId.
        first: dict[str, int] = {}
        for i, frame in enumerate(self.model.frames):
            first.setdefault(frame.name, i)
        self._frame_ids = {name: first[name] for name in self.frame_names}
        # Friction terms are skipped entirely on frictionless robots (the theses' models).
        self.has_friction = bool(np.any(self.viscous) or np.any(self.coulomb))
        self.has_inertia = any(f.mass > 0 or any(f.inertia) or f.rotor_inertia > 0 for f in description.frames)
        if self.has_inertia:
            self._check_mass_matrix()

    def _check_mass_matrix(self) -> None:
        """Refuse a numerically singular M(q) (a 1e-200 kg end link): ABA would return NaN silently.

        Checked at q = 0 clipped to the limits; arm15's M has a condition number of 1e7, a
        singular one 1e16 and more, so the bound 1e12 leaves a margin on both sides.
        """
        from .models.description import ModelFileError

        M = self.mass_matrix(np.clip(self.q_zero, self.q_min, self.q_max))
        values, vectors = np.linalg.eigh(M)
        if not values[0] > 1e-12 * values[-1]:
            joint = self.joint_names[int(np.argmax(np.abs(vectors[:, 0])))]
            raise ModelFileError(self.description.path, [
                f"frame {joint!r}: the mass matrix is singular at q = 0 (eigenvalues {values[0]:.3g} to "
                f"{values[-1]:.3g} kg·m²): this joint moves (almost) nothing; give its link mass and "
                f"inertia or a rotor_inertia"])

    @property
    def name(self) -> str:
        return self.description.name

    def copy(self) -> "Robot":
        """A Robot sharing the description but with its own model and data."""
        return Robot(self.description)

    def frame_id(self, frame: str) -> int:
        """Pinocchio frame index of a frame name; ValueError naming the known frames."""
        try:
            return self._frame_ids[frame]
        except (KeyError, TypeError):
            raise ValueError(f"unknown frame {frame!r}; frames are {self.frame_names}") from None

    def joint_index(self, joint: str) -> int:
        """Index of an actuated joint in q; ValueError naming the known joints."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            if joint in self.full_joint_names:
                leader = self.description.frame(joint).coupling.leader
                raise ValueError(f"joint {joint!r} is coupled to {leader!r}: not an actuated coordinate; "
                                 f"actuated joints are {self.joint_names}") from None
            raise ValueError(f"unknown joint {joint!r}; joints are {self.joint_names}") from None

    def full_configuration(self, q) -> np.ndarray:
        """Every joint's position ``G q_a + q₀`` from the actuated ones; (n_full,).

        Examples
        --------
        >>> import limbsim
        >>> hand = limbsim.load("hand9")
        >>> bool((hand.full_configuration(hand.q_zero + 0.1) == 0.1).all())
        True
        """
        q = checked_vector(q, self.n, "q")
        return self.coupling_matrix @ q + self.coupling_offset if self.is_coupled else q.copy()

    def full_velocity(self, qd) -> np.ndarray:
        """Every joint's velocity (or acceleration) ``G q̇_a``; (n_full,)."""
        qd = checked_vector(qd, self.n, "qd")
        return self.coupling_matrix @ qd if self.is_coupled else qd.copy()

    def random_configuration(self, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """A configuration drawn uniformly within the joint limits; (n,).

        `rng` is a NumPy Generator, a seed, or None for fresh entropy.
        """
        return np.random.default_rng(rng).uniform(self.q_min, self.q_max)

    def parameter_table(self) -> list[dict]:
        """The Khalil–Kleinfinger table: one row per frame, angles in degrees."""
        rows = []
        for j, f in enumerate(self.description.frames, start=1):
            rows.append({
                "j": j, "name": f.name, "a(j)": f.antecedent,
                "σ": {"revolute": 0, "prismatic": 1, "fixed": 2}[f.joint_type],
                "γ [°]": math.degrees(f.gamma), "b [m]": f.b, "α [°]": math.degrees(f.alpha),
                "d [m]": f.d, "θ [°]": math.degrees(f.theta), "r [m]": f.r,
            })
        return rows

    def __repr__(self) -> str:
        coupled = f" ({self.n_full} joints, {self.n_full - self.n} coupled)" if self.is_coupled else ""
        head = f"Robot {self.name!r}: {self.n} DOF{coupled}, {len(self.description.frames)} frames"
        cols = ["j", "name", "a(j)", "σ", "γ [°]", "b [m]", "α [°]", "d [m]", "θ [°]", "r [m]"]
        rows = [[_fmt(row[c]) for c in cols] for row in self.parameter_table()]
        widths = [max(len(c), *(len(r[i]) for r in rows)) for i, c in enumerate(cols)]
        line = lambda cells: "  ".join(cell.rjust(w) for cell, w in zip(cells, widths))
        return "\n".join([head, line(cols), *(line(r) for r in rows)])


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)

"""Direct geometric and kinematic models (seed 000 §1.5.1, seed 002 §3.1.1), via Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._checks import as_array, checked_vector

__all__ = ["ForwardKinematics", "REFERENCES"]

#: Jacobian reference frames: name -> Pinocchio ReferenceFrame.
REFERENCES = {
    "world": pin.ReferenceFrame.WORLD,
    "local": pin.ReferenceFrame.LOCAL,
    "world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}


class ForwardKinematics:
    """Poses and Jacobians of the frames of a :class:`limbsim.Robot` (mixin)."""

    def frame_pose(self, q, frame: str) -> np.ndarray:
        """Pose of a frame in the world.

        Parameters
        ----------
        q : (n,) array_like
            Joint positions [rad or m].
        frame : str
            A frame name (joints, fingertips, ``"base"``).

        Returns
        -------
        (4, 4) ndarray
            Homogeneous transform world ← frame.

        Raises
        ------
        ValueError
            If `q` has the wrong shape or is not finite, or `frame` is unknown.

        Examples
        --------
        >>> import limbsim
        >>> hand = limbsim.load("hand9")
        >>> hand.frame_pose(hand.q_zero, "middle_tip")[:3, 3].round(3)
        array([0.   , 0.   , 0.123])
        """
        q = checked_vector(q, self.n, "q")
        fid = self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def frame_poses(self, q) -> dict[str, np.ndarray]:
        """Poses of every frame in the world, ``{name: (4, 4) ndarray}``."""
        q = checked_vector(q, self.n, "q")
        pin.framesForwardKinematics(self.model, self.data, q)
        return {name: self.data.oMf[fid].homogeneous for name, fid in self._frame_ids.items()}

    def jacobian(self, q, frame: str, reference: str = "world_aligned") -> np.ndarray:
        """Geometric Jacobian of a frame.

        Parameters
        ----------
        q : (n,) array_like
            Joint positions.
        frame : str
            Frame name.
        reference : {"world", "local", "world_aligned"}
            Where the frame's spatial velocity ``(v, ω) = J q̇`` is expressed:

            - ``"world_aligned"``: v is the velocity of the frame's origin and ω its
              angular velocity, both in world axes (what the theses call J);
            - ``"local"``: the same in the frame's own axes;
            - ``"world"``: spatial velocity of the body at the world origin, in world
              axes (Featherstone's convention).

        Returns
        -------
        (6, n) ndarray
            Rows 0–2 linear velocity [m/s per unit q̇], rows 3–5 angular [rad/s].
        """
        q = checked_vector(q, self.n, "q")
        try:
            ref = REFERENCES[reference]
        except KeyError:
            raise ValueError(f"reference must be one of {sorted(REFERENCES)}, got {reference!r}") from None
        return pin.computeFrameJacobian(self.model, self.data, q, self.frame_id(frame), ref)

    def point_jacobian(self, q, frame: str, point) -> np.ndarray:
        """Jacobian of the world velocity of a point fixed in a frame.

        This is the map of seed 000 Appendix B: a contact at a distance along a
        phalanx, ``ṗ = J_p q̇``, and by virtual work ``τ = J_pᵀ F``.

        Parameters
        ----------
        q : (n,) array_like
            Joint positions.
        frame : str
            The frame the point is fixed in.
        point : (3,) array_like
            The point in that frame's coordinates [m].

        Returns
        -------
        (3, n) ndarray
            Linear velocity of the point in world axes.
        """
        q = checked_vector(q, self.n, "q")
        point = as_array(point, (3,), "point")
        fid = self.frame_id(frame)
        J = pin.computeFrameJacobian(self.model, self.data, q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        offset = self.data.oMf[fid].rotation @ point
        # v_p = v_o + ω × r = v_o − [r]× ω
        return J[:3] - pin.skew(offset) @ J[3:]

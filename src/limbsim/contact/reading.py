"""What a force sensor reports: the interface between contact (any simulator, a real hand) and control."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["ForceReading"]


class ForceReading(NamedTuple):
    """Forces measured at k contact points at one instant.

    The limbsim contact model, a MuJoCo co-simulation or fingertip sensors on a
    real hand all produce this; force controllers and the grasp supervisor
    consume only this.

    Attributes
    ----------
    force : (k, 3) ndarray
        Force each point exerts *on the environment*, world axes [N] (the F of
        seed 000 eq 2.23, τ = Jᵀ F).
    normal : (k, 3) ndarray
        Unit surface normal at each contact, pointing from the surface toward the
        robot; zero rows where there is no contact.
    in_contact : (k,) bool ndarray
    """

    force: np.ndarray
    normal: np.ndarray
    in_contact: np.ndarray

    @property
    def normal_force(self) -> np.ndarray:
        """Magnitude of the pressing (normal) force at each point, (k,) [N] ≥ 0."""
        return np.maximum(0.0, -np.einsum("ij,ij->i", self.force, self.normal))

    @property
    def tangential_force(self) -> np.ndarray:
        """Tangential part of each force, (k, 3) [N]."""
        return self.force + self.normal_force[:, None] * self.normal

"""The physically consistent fit of a bench estimate: its inertial part made physical, friction and offsets kept.

:func:`limbsim.dynamics.identification.physically_consistent_estimate` works on the base
parameters without friction; a bench estimate (:mod:`.estimators`) has friction and offset
columns as well. Its inertial block (the base parameters computed without friction are the
same combinations, in the same order) and that block's covariance go through the log-Cholesky
fit, so every link gets a positive mass and a positive-definite pseudo-inertia (inertia about
the centre of mass positive definite, triangle inequality); the friction and offset estimates
are kept as they are.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..dynamics.base_parameters import BaseParameters
from ..dynamics.identification import Estimate, physically_consistent_estimate

__all__ = ["inertial_indices", "consistent_fit"]


def inertial_indices(base_friction: BaseParameters, base_rigid: BaseParameters) -> np.ndarray:
    """Positions of `base_rigid`'s parameters among `base_friction`'s; ValueError if they differ."""
    names = base_friction.base_names
    rigid = [i for i, name in enumerate(names) if not name.startswith(("FV", "FS"))]
    if [names[i] for i in rigid] != base_rigid.base_names:
        raise ValueError("the base parameters with and without friction group the inertial parameters differently")
    return np.array(rigid)


def consistent_fit(base_friction: BaseParameters, base_rigid: BaseParameters, estimate: Estimate,
                   prior: np.ndarray, max_evaluations: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """Physically consistent version of a bench estimate.

    Parameters
    ----------
    base_friction, base_rigid : BaseParameters
        The robot's base parameters with and without friction.
    estimate : Estimate
        A bench estimate (base parameters with friction, then offsets).
    prior : (n·11,) ndarray
        Standard inertial parameters the unidentifiable directions are pulled toward (CAD values).
    max_evaluations : int
        Budget of the trust-region solver.

    Returns
    -------
    values : (p,) ndarray
        The estimate with its inertial block replaced by the consistent one.
    standard : (n·11,) ndarray
        The consistent standard parameters (masses, first moments, inertias, rotor inertias).
    """
    idx = inertial_indices(base_friction, base_rigid)
    block = replace(estimate, values=estimate.values[idx], std=estimate.std[idx],
                    covariance=estimate.covariance[np.ix_(idx, idx)])
    standard = physically_consistent_estimate(base_rigid, block, prior, max_evaluations=max_evaluations)
    values = estimate.values.copy()
    values[idx] = base_rigid.values(standard)
    return values, standard

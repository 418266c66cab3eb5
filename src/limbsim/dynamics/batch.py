"""Inverse and forward dynamics of many states at once: Pinocchio's parallel RNEA and ABA.

A study evaluates the same robot at thousands of states (a sizing trajectory, an
identification regressor, a Monte Carlo over initial conditions). A Python loop
of ``pin.rnea`` pays the binding and argument checks per state;
``pinocchio.rneaInParallel`` / ``abaInParallel`` take the states as the columns of
one matrix and run over a :class:`pinocchio.ModelPool` (one ``Data`` per thread),
in C++. Inverse dynamics gives the per-call result bit for bit; forward dynamics
differs by rounding only (ABA in the WORLD convention, see
:meth:`BatchDynamics.forward_dynamics_batch`). Friction and rotor inertia are
included as in :meth:`~limbsim.dynamics.rigid_body.RigidBodyDynamics.inverse_dynamics`.

Inside a Dask worker the study already uses every core, one process each, so the
default is one thread: the gain is the loop moved into C++, not more threads.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._checks import as_array

__all__ = ["BatchDynamics"]


class BatchDynamics:
    """Batch methods of a :class:`limbsim.Robot` (mixin): states are rows, shapes (N, n)."""

    def _pool(self, threads: int) -> pin.ModelPool:
        pool = getattr(self, "_model_pool", None)
        if pool is None or pool.size() < threads:
            pool = self._model_pool = pin.ModelPool(self.model, threads)
        return pool

    def _states(self, arrays: dict, threads: int) -> tuple[list[np.ndarray], int]:
        """The (N, n) arrays checked and transposed to Pinocchio's (n, N) column layout."""
        if not (isinstance(threads, int) and threads >= 1):
            raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
        first = np.asarray(next(iter(arrays.values())))
        count = first.shape[0] if first.ndim == 2 else -1
        if count < 1:
            raise ValueError(f"{next(iter(arrays))} must have shape (N, {self.n}) with N >= 1, got {first.shape}")
        return [np.asfortranarray(as_array(v, (count, self.n), k).T) for k, v in arrays.items()], count

    def inverse_dynamics_batch(self, Q, V, A, threads: int = 1) -> np.ndarray:
        """τ for N states at once (RNEA in parallel, friction added as in ``inverse_dynamics``).

        Parameters
        ----------
        Q, V, A : (N, n) array_like
            Positions, velocities, accelerations, one state per row.
        threads : int
            Pinocchio threads (1 inside a study worker: the processes use the cores).

        Returns
        -------
        (N, n) ndarray
            Row k equals ``inverse_dynamics(Q[k], V[k], A[k])``.

        Raises
        ------
        ValueError
            Naming the argument with the wrong shape or a NaN/inf entry.

        Examples
        --------
        >>> import numpy as np, limbsim
        >>> hand = limbsim.load("hand9")
        >>> Q = np.random.default_rng(0).uniform(-1, 1, (5, hand.n))
        >>> tau = hand.inverse_dynamics_batch(Q, 0 * Q, 0 * Q)
        >>> tau.shape, bool(np.allclose(tau[3], hand.gravity(Q[3]), rtol=0, atol=1e-12))
        ((5, 9), True)
        """
        (q, v, a), count = self._states({"Q": Q, "V": V, "A": A}, threads)
        # reshape: for a one-joint robot Pinocchio returns a vector, not a 1 × N matrix.
        tau = np.asarray(pin.rneaInParallel(threads, self._pool(threads), q, v, a)).reshape(self.n, count).T.copy()
        # The per-call friction term, added in the same order (bit-for-bit the per-call result).
        return tau + (self.viscous * v.T + self.coulomb * np.sign(v.T)) if self.has_friction else tau

    def forward_dynamics_batch(self, Q, V, T, threads: int = 1) -> np.ndarray:
        """q̈ for N states at once (ABA in parallel; coupled robots, which ABA cannot take, loop).

        Parameters
        ----------
        Q, V, T : (N, n) array_like
            Positions, velocities, joint torques, one state per row.
        threads : int

        Returns
        -------
        (N, n) ndarray
            Row k equals ``forward_dynamics(Q[k], V[k], T[k])``: both run ABA in ``ABA_CONVENTION``
            (``abaInParallel``'s WORLD convention).

        Raises
        ------
        ValueError
            Naming the argument with the wrong shape or a NaN/inf entry, or for a kinematic description.

        Examples
        --------
        >>> import numpy as np, limbsim
        >>> hand = limbsim.load("hand9")
        >>> Q = np.zeros((2, hand.n))
        >>> qdd = hand.forward_dynamics_batch(Q, Q, hand.inverse_dynamics_batch(Q, Q, Q + 1.0))
        >>> bool(np.allclose(qdd, 1.0))
        True
        """
        (q, v, tau), count = self._states({"Q": Q, "V": V, "T": T}, threads)
        if not self.has_inertia or self.is_coupled:
            return np.array([self.forward_dynamics(q[:, k], v[:, k], tau[:, k]) for k in range(count)])
        if self.has_friction:
            tau = tau - (self.viscous[:, None] * v + self.coulomb[:, None] * np.sign(v))
        qdd = pin.abaInParallel(threads, self._pool(threads), q, v, np.asfortranarray(tau))
        return np.asarray(qdd).reshape(self.n, count).T.copy()

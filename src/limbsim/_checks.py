"""Argument checks shared by the public API: cheap, and every message names the argument."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["as_vector", "as_array", "finite_sum_of_squares"]


def as_vector(value, n: int, name: str) -> np.ndarray:
    """`value` as a finite float vector of shape (n,).

    Raises
    ------
    ValueError
        Naming `name` when the shape is wrong or an entry is NaN or infinite.
    """
    x = np.asarray(value, dtype=float)
    if x.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {x.shape}")
    # One dot product is the cheapest finiteness test: NaN or inf anywhere propagates.
    if not np.isfinite(x @ x):
        if np.all(np.isfinite(x)):  # overflow of huge but finite entries
            return x
        raise ValueError(f"{name} contains NaN or infinite entries: {x}")
    return x


def as_array(value, shape: tuple[int, ...], name: str) -> np.ndarray:
    """`value` as a finite float array of the given shape; ValueError naming `name` otherwise."""
    x = np.asarray(value, dtype=float)
    if x.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} contains NaN or infinite entries")
    return x


def finite_sum_of_squares(x) -> bool:
    """Hot-path test: `x` is an array whose entries are all finite.

    One dot product (about 0.3 µs) instead of ``np.isfinite(x).all()`` (about
    1 µs): a NaN or inf anywhere makes the sum of squares non-finite. False for
    anything that is not an array, and for huge finite entries whose squares
    overflow; callers then take the slow path, :func:`as_vector`, which decides.
    """
    try:
        return math.isfinite(x.dot(x))
    except (AttributeError, TypeError, ValueError):
        return False

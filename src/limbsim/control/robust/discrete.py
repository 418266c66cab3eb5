"""The discrete controller: discretisation, stepping and JSON export.

A controller from the error e [m] to the voltage u [V] is kept as a discrete state-space
system x[k+1] = A·x[k] + B·e[k], u[k] = C·x[k] + D·e[k] at sample time Ts. It is the
feedback part of the deployed loop (:class:`.loop.ControlLoop`), whose C export
(:mod:`.loop_c`) contains it with the rest of the loop.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np

from ..._checks import as_array
from ...io import atomic_write_text

__all__ = ["DiscreteController"]


@dataclass
class DiscreteController:
    """x[k+1] = A·x[k] + B·e[k], u[k] = C·x[k] + D·e[k], sample time Ts [s].

    Attributes
    ----------
    A : (n, n) ndarray ; B : (n,) ndarray ; C : (n,) ndarray ; D : float ; Ts : float
    name : str
        A C identifier, the prefix of the loop's C symbols (:mod:`.loop_c`).
    schedule : (x, gain) pair of 1-D arrays, optional
        Gain scheduling on the measured position y [m]: the output is gain(y)·u with gain
        interpolated linearly in the table (held constant beyond its ends); x strictly
        increasing, gains positive. The state is shared by every gain, so the scheduler has
        no switching transient (bumpless).

    Examples
    --------
    >>> c = DiscreteController.from_continuous(control.tf([2.0], [1.0, 1.0]), 0.01)
    >>> u = [c.step(1.0) for _ in range(2000)]
    >>> round(u[-1], 6)   # DC gain of 2/(s + 1)
    2.0
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float
    Ts: float
    name: str = "limbsim_controller"
    schedule: tuple | None = None
    state: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        A = np.atleast_2d(_numbers(self.A, "A"))
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise ValueError(f"A must be a finite square matrix, got shape {A.shape}")
        n = A.shape[0]
        self.A = A
        self.B = _entries(self.B, n, "B")
        self.C = _entries(self.C, n, "C")
        D = _numbers(self.D, "D")
        if D.size != 1:
            raise ValueError(f"D must be a scalar (a SISO feedthrough), got shape {D.shape}")
        self.D = float(D.reshape(()))
        self.Ts = _sample_time(self.Ts)
        if not (isinstance(self.name, str) and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", self.name)):
            raise ValueError(f"name must be a C identifier, got {self.name!r}")
        if self.schedule is not None:
            try:
                xs, gs = self.schedule
            except (TypeError, ValueError):
                raise ValueError("schedule must be a pair (x, gain) of 1-D arrays") from None
            xs, gs = _numbers(xs, "schedule x").ravel(), _numbers(gs, "schedule gain").ravel()
            if xs.size < 2 or xs.size != gs.size or np.any(np.diff(xs) <= 0) or np.any(gs <= 0):
                raise ValueError("schedule: x must be strictly increasing with ≥ 2 points and one positive gain each")
            self.schedule = (xs, gs)
        self.state = np.zeros(n)

    def gain_at(self, y):
        """The scheduled gain at measured position(s) y [m] (1 without a schedule)."""
        if self.schedule is None:
            return np.ones_like(np.asarray(y, dtype=float))
        return np.interp(y, *self.schedule)

    @classmethod
    def from_continuous(cls, K, Ts: float, method: str = "tustin", name: str = "limbsim_controller"):
        """Discretise a continuous SISO controller (``control.c2d``; Tustin by default)."""
        Ts = _sample_time(Ts)
        Kd = control.c2d(control.ss(K), Ts, method=method)
        return cls(Kd.A, Kd.B, Kd.C, Kd.D, Ts, name=name)

    @property
    def order(self) -> int:
        return self.A.shape[0]

    def reset(self) -> None:
        self.state = np.zeros(self.order)

    def step(self, e: float, y: float = 0.0) -> float:
        """One sample: the output u[k] for error e[k] [m] (scaled by the scheduled gain at the
        measured position y [m]), then the state update. Returns u [V]."""
        x = self.state
        u = float(self.C @ x) + self.D * e
        self.state = self.A @ x + self.B * e
        return u * float(self.gain_at(y))

    def run(self, errors) -> np.ndarray:
        """Outputs for a recorded error sequence, from the zero state (the state is reset)."""
        self.reset()
        return np.array([self.step(float(e)) for e in np.asarray(errors, dtype=float)])

    def to_ss(self) -> control.StateSpace:
        return control.ss(self.A, self.B.reshape(-1, 1), self.C.reshape(1, -1), self.D, self.Ts)

    # --- export -------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = {"name": self.name, "Ts": self.Ts, "order": self.order,
             "form": "x[k+1] = A x[k] + B e[k]; u[k] = C x[k] + D e[k]; e in m, u in V",
             "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D}
        if self.schedule is not None:
            d["schedule"] = {"form": "u[k] *= gain(y[k]), linear interpolation in y [m]",
                             "x": self.schedule[0].tolist(), "gain": self.schedule[1].tolist()}
        return d

    def to_json(self, path: str | Path) -> Path:
        """Write the coefficients as JSON (round-trips exactly through :meth:`from_json`)."""
        return atomic_write_text(path, json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def from_json(cls, path: str | Path) -> "DiscreteController":
        path = Path(path)
        try:
            d = json.loads(path.read_text(encoding="utf-8"))
            sched = d.get("schedule")
            return cls(d["A"], d["B"], d["C"], d["D"], float(d["Ts"]), name=d.get("name", "limbsim_controller"),
                       schedule=None if sched is None else (sched["x"], sched["gain"]))
        except (OSError, ValueError, KeyError, TypeError) as exc:   # ValueError: bad coefficients, or not JSON
            raise ValueError(f"{path}: not a controller JSON file: {exc}") from None

def _numbers(value, name: str) -> np.ndarray:
    """`value` as a finite float array of whatever shape it has (ValueError naming `name` otherwise)."""
    try:
        shape = np.shape(value)
    except ValueError:          # ragged nesting: as_array's conversion reports it
        shape = None
    return as_array(value, shape, name)


def _entries(value, n: int, name: str) -> np.ndarray:
    """`value` as a finite (n,) vector; control's (n, 1) column and (1, n) row are accepted as well."""
    x = _numbers(value, name)
    if x.size != n:
        raise ValueError(f"{name} must have {n} entries (one per state of A), got shape {x.shape}")
    return x.reshape(n)


def _sample_time(value) -> float:
    try:
        Ts = float(value)
    except (TypeError, ValueError):
        Ts = math.nan
    if not (math.isfinite(Ts) and Ts > 0):
        raise ValueError(f"Ts must be a positive sample time, got {value!r}")
    return Ts

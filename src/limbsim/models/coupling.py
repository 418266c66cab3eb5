"""Coupled (underactuated) joints: a joint driven by another, ``q_f = ratio · q_l + offset``.

Most prosthetic hands drive PIP and DIP of a finger by one motor through a
linkage or a tendon. A *follower* frame names its *leader* joint; a leader may
itself be a follower (a chain MCP → PIP → DIP), and every follower resolves to
its ultimate *actuated* leader by composing the affine maps::

    q_f = r₂ (r₁ q_a + o₁) + o₂ = (r₂ r₁) q_a + (r₂ o₁ + o₂)

The full configuration is then ``q = G q_a + q₀`` with the coupling matrix
``G`` (n × n_a, one 1 per actuated joint and the composed ratio per follower)
and the offset ``q₀``. Constant G makes velocities and accelerations follow
``q̇ = G q̇_a``, ``q̈ = G q̈_a``, and by virtual work the actuated dynamics are
``M_a = Gᵀ M G``, ``τ_a = Gᵀ τ`` (Khalil & Dombre 2002, §9.10 on closed loops
with one input per loop, here with a linear constraint).

This module parses the ``coupling`` field of a frame and checks the couplings
of a description (:func:`coupling_problems`), and computes G and q₀
(:func:`coupling_map`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Coupling", "CouplingMap", "parse_coupling", "coupling_problems", "coupling_map",
           "FOLLOWER_FORBIDDEN"]

_KEYS = {"leader", "ratio", "offset"}

#: Fields a follower frame does not take: its drive is its leader's (give them on the leader,
#: reflected), and its speed follows from the leader's.
FOLLOWER_FORBIDDEN = ("rotor_inertia", "viscous", "coulomb", "effort_limit", "velocity_limit", "drive")


@dataclass(frozen=True)
class Coupling:
    """A follower's coupling to its (direct) leader: ``q = ratio · q_leader + offset``.

    Attributes
    ----------
    leader : str
        The leading joint's frame name.
    ratio : float
        Non-zero [rad/rad, m/m, or mixed for a revolute follower of a prismatic leader].
    offset : float
        In the follower's unit [rad or m].
    """

    leader: str
    ratio: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class CouplingMap:
    """The full configuration as an affine map of the actuated one: ``q = G q_a + offset``.

    Attributes
    ----------
    actuated : tuple of int
        Index in the full joint vector of each actuated joint, in order.
    G : (n, n_a) ndarray
    offset : (n,) ndarray
    leader : tuple of int
        For each full joint, the index (in q_a) of its ultimate actuated leader (itself if actuated).
    ratio : (n,) ndarray
        The composed ratio of each full joint to its ultimate leader (1 for an actuated joint).
    """

    actuated: tuple[int, ...]
    G: np.ndarray
    offset: np.ndarray
    leader: tuple[int, ...]
    ratio: np.ndarray

    @property
    def coupled(self) -> bool:
        """True when some joint follows another."""
        return len(self.actuated) < len(self.leader)


def parse_coupling(value, where: str, fail, angle_scale: float, joint_type: str) -> Coupling | None:
    """Read a frame's ``coupling`` table; report problems through ``fail(where, message)``.

    `angle_scale` converts the file's angle unit to radians; it applies to the offset of a
    revolute follower.
    """
    if not isinstance(value, dict):
        fail(where, f"field 'coupling' must be a table {{ leader = ..., ratio = ..., offset = ... }}, got {value!r}")
        return None
    for key in sorted(set(value) - _KEYS):
        fail(where, f"field 'coupling.{key}': unknown (allowed: {', '.join(sorted(_KEYS))})")
    if joint_type == "fixed":
        fail(where, "field 'coupling' is given for a fixed frame, which has no joint to couple")
    leader = value.get("leader")
    if not isinstance(leader, str) or not leader:
        fail(where, f"field 'coupling.leader' must name the leading joint, got {leader!r}")
        leader = ""
    numbers = {}
    for key, default in (("ratio", 1.0), ("offset", 0.0)):
        v = value.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            fail(where, f"field 'coupling.{key}' must be a finite number, got {v!r}")
            v = default
        numbers[key] = float(v)
    if numbers["ratio"] == 0:
        fail(where, "field 'coupling.ratio' is 0: a joint that does not move is a fixed frame")
    offset = numbers["offset"] * (angle_scale if joint_type == "revolute" else 1.0)
    return Coupling(leader=leader, ratio=numbers["ratio"], offset=offset)


def _resolve(frames, name: str, seen: tuple = ()) -> tuple[str, float, float] | str:
    """(ultimate leader, composed ratio, composed offset) of joint `name`, or a problem message."""
    by_name = {f.name: f for f in frames}
    ratio, offset, chain = 1.0, 0.0, [name]
    f = by_name[name]
    while f.coupling is not None:
        leader = by_name.get(f.coupling.leader)
        if leader is None or not leader.is_joint:
            return "unresolved"
        ratio, offset = ratio * f.coupling.ratio, offset + ratio * f.coupling.offset
        if leader.name in chain:
            return f"cycle of couplings {' -> '.join(chain + [leader.name])}"
        chain.append(leader.name)
        f = leader
    return f.name, ratio, offset


def coupling_problems(frames) -> list[tuple[str, str]]:
    """Every problem of the couplings of frames in tree order, as ``(where, message)`` pairs.

    Checked: the leader exists and is a joint; no cycle; the ultimate leader comes before its
    follower in the joint order (Pinocchio's mimic joints need it); a follower's limits contain
    the range its leader's limits map to (otherwise the coupling would drive it past them).
    """
    problems = []
    joints = [f for f in frames if f.is_joint]
    order = {f.name: i for i, f in enumerate(joints)}
    by_name = {f.name: f for f in frames}
    for f in joints:
        if f.coupling is None:
            continue
        where, lead = f"frame {f.name!r}", f.coupling.leader
        if lead not in by_name:
            problems.append((where, f"field 'coupling.leader': unknown joint {lead!r}; "
                                    f"joints are {[j.name for j in joints]}"))
            continue
        if not by_name[lead].is_joint:
            problems.append((where, f"field 'coupling.leader': {lead!r} is a fixed frame, not a joint"))
            continue
        resolved = _resolve(frames, f.name)
        if isinstance(resolved, str):
            if resolved != "unresolved":
                problems.append((where, f"field 'coupling.leader': {resolved}"))
            continue
        top, ratio, offset = resolved
        if order[top] > order[f.name]:
            problems.append((where, f"field 'coupling.leader': the actuated leader {top!r} comes after "
                                    f"{f.name!r} in the joint order; list its branch first"))
            continue
        leader = by_name[top]
        if leader.joint_type == f.joint_type and all(math.isfinite(v) for v in (f.lower, f.upper)):
            ends = sorted((ratio * leader.lower + offset, ratio * leader.upper + offset))
            tol = 1e-9 * max(1.0, abs(ends[0]), abs(ends[1]))
            if ends[0] < f.lower - tol or ends[1] > f.upper + tol:
                problems.append((where, f"field 'limits' [{f.lower:.6g}, {f.upper:.6g}] (SI) do not contain "
                                        f"[{ends[0]:.6g}, {ends[1]:.6g}], where the coupling to {top!r} drives it"))
    return problems


def coupling_map(description) -> CouplingMap:
    """G, the offset and the actuated joints of a (validated) description.

    Examples
    --------
    >>> import limbsim
    >>> cmap = coupling_map(limbsim.load("hand9").description)
    >>> cmap.coupled, cmap.G.shape
    (False, (9, 9))
    """
    joints = description.joints
    index = {f.name: i for i, f in enumerate(joints)}
    actuated = tuple(i for i, f in enumerate(joints) if f.coupling is None)
    column = {i: k for k, i in enumerate(actuated)}
    G = np.zeros((len(joints), len(actuated)))
    offset, ratio, leader = np.zeros(len(joints)), np.ones(len(joints)), []
    for i, f in enumerate(joints):
        top, r, o = _resolve(description.frames, f.name)
        k = column[index[top]]
        G[i, k], offset[i], ratio[i] = r, o, r
        leader.append(k)
    return CouplingMap(actuated=actuated, G=G, offset=offset, leader=tuple(leader), ratio=ratio)

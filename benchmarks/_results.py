"""Shared by the benchmarks: timing and writing one's own section of RESULTS.md."""

from __future__ import annotations

import platform
import re
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from limbsim.io import atomic_write_text
from limbsim.models.urdf import export_urdf

RESULTS = Path(__file__).with_name("RESULTS.md")


def per_call(fn, number: int = 2000, repeat: int = 7) -> float:
    """Best-of-`repeat` time of one call of `fn` [s], each repeat averaging `number` calls."""
    fn()  # warm caches and lazy imports
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def best_of(fn, repeat: int = 3) -> tuple[float, object]:
    """Best-of-`repeat` wall time of one call of `fn` [s], and what the last call returned."""
    best, out = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def rtb_peer(robot) -> tuple[object, np.ndarray]:
    """Robotics Toolbox for Python's model of `robot`, read from the URDF limbsim exports.

    Returns
    -------
    (roboticstoolbox.Robot, (n,) ndarray of int)
        The peer, and where each of our joints sits in its joint order: our joint j is its ``perm[j]``,
        so ``x_rtb[perm] = x`` and ``x = x_rtb[perm]``.

    Raises
    ------
    ImportError
        When roboticstoolbox-python is not installed (``pip install -e '.[bench]'``).
    """
    import roboticstoolbox as rtb

    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        peer = rtb.Robot.URDF(str(export_urdf(robot, Path(tmp) / f"{robot.name}.urdf")))
    # RTB orders joints as it walks the URDF tree; map ours onto its by link name.
    jindex = {link.name: link.jindex for link in peer.links if link.isjoint}
    return peer, np.array([jindex[j] for j in robot.joint_names])


def write_section(name: str, body: str) -> None:
    """Replace (or append) the section between this benchmark's markers in RESULTS.md."""
    start, end = f"<!-- {name} start -->", f"<!-- {name} end -->"
    stamp = f"_{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.processor() or platform.machine()}, " \
            f"Python {platform.python_version()}_"
    block = f"{start}\n{body.rstrip()}\n\n{stamp}\n{end}"
    text = RESULTS.read_text() if RESULTS.exists() else "# Benchmark results\n\nWritten by the scripts in this folder; " \
        "each compares limbsim with a peer measured in the same run.\n"
    pattern = re.compile(re.escape(start) + ".*?" + re.escape(end), re.S)
    text = pattern.sub(lambda m: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block + "\n"
    atomic_write_text(RESULTS, text)

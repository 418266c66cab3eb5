"""Shared by the benchmarks: timing and writing one's own section of RESULTS.md."""

from __future__ import annotations

import platform
import re
import time
from pathlib import Path

from limbsim.io import atomic_write_text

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

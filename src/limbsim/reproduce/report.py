"""The reproduction report: sections of comparisons, text and figures, written as Markdown."""

from __future__ import annotations

import importlib
import math
import shutil
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..io import atomic_write_text

__all__ = ["Comparison", "Section", "ReportContext", "write_report", "run_section"]


@dataclass
class Comparison:
    """One reproduced number beside the thesis's.

    Attributes
    ----------
    quantity : str
        What is compared, with its unit.
    thesis : str
        The thesis's value as printed, with its source (table, figure, equation).
    limbsim : str
        Our value.
    agrees : bool or None
        True/False when there is a criterion, None when the comparison is only shown.
    note : str
        Why they differ, when they do.
    """

    quantity: str
    thesis: str
    limbsim: str
    agrees: bool | None = None
    note: str = ""


@dataclass
class Section:
    """One section of the report."""

    title: str
    text: str = ""
    comparisons: list[Comparison] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)  # (file name in out dir, caption)
    error: str = ""


@dataclass
class ReportContext:
    """What a section gets: where to write, and how to report progress.

    Attributes
    ----------
    out_dir : Path
        Directory for the section's figures and data (already exists).
    progress : callable(str)
        Call with a short message at each step of a long run.
    quick : bool
        When True, sections may use coarser settings (used by the tests).
    """

    out_dir: Path
    progress: Callable[[str], None] = lambda message: None
    quick: bool = False


def run_section(target: str, ctx: ReportContext) -> Section:
    """Import and run one section; a failure becomes a section that says so."""
    module_name, func_name = target.split(":")
    try:
        func = getattr(importlib.import_module(module_name), func_name)
        return func(ctx)
    except Exception as exc:  # a broken section must not hide the others
        return Section(title=target, error=f"{type(exc).__name__}: {exc}\n\n{traceback.format_exc()}")


def _cell(text: str) -> str:
    """Table cell text: a literal '|' (as in |x|) would end the cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def _status(agrees: bool | None) -> str:
    return {True: "✔ agrees", False: "✘ differs", None: "—"}[agrees]


def render_markdown(sections: list[Section], elapsed: float) -> str:
    lines = [
        "# limbsim reproduction report",
        "",
        "Each section regenerates a result of the source theses from limbsim's models and shows the "
        "thesis's value beside ours. Differences are reported, not tuned away.",
        "",
        f"Generated in {elapsed:.1f} s.",
        "",
        "| section | comparisons | agree | differ |",
        "|---|---|---|---|",
    ]
    for s in sections:
        agree = sum(c.agrees is True for c in s.comparisons)
        differ = sum(c.agrees is False for c in s.comparisons)
        status = " (**failed to run**)" if s.error else ""
        lines.append(f"| {s.title}{status} | {len(s.comparisons)} | {agree} | {differ} |")
    for s in sections:
        lines += ["", f"## {s.title}", ""]
        if s.error:
            lines += ["**This section failed to run:**", "", "```", s.error.strip(), "```", ""]
        if s.text:
            lines += [s.text.strip(), ""]
        if s.comparisons:
            lines += ["| quantity | thesis | limbsim | status | note |", "|---|---|---|---|---|"]
            for c in s.comparisons:
                cells = (c.quantity, c.thesis, c.limbsim, _status(c.agrees), c.note)
                lines.append("| " + " | ".join(_cell(x) for x in cells) + " |")
            lines.append("")
        for name, caption in s.figures:
            lines += [f"![{caption}]({name})", "", f"*{caption}*", ""]
    return "\n".join(lines) + "\n"


def write_report(out_dir: str | Path, sections: dict[str, str], progress: Callable[[str], None] = print,
                 quick: bool = False) -> tuple[Path, list[Section]]:
    """Run the sections and write ``report.md`` with their figures into `out_dir`.

    Figures are written into a temporary directory first and moved in at the
    end, so an interrupted run leaves no half-written report.

    Returns
    -------
    (Path, list of Section)
        The report file and the sections as run.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results = []
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=".reproduce.") as tmp:
        ctx = ReportContext(out_dir=Path(tmp), progress=progress, quick=quick)
        for key, target in sections.items():
            progress(f"section {key}")
            results.append(run_section(target, ctx))
        for item in Path(tmp).iterdir():
            dest = out_dir / item.name
            if dest.is_dir():
                shutil.rmtree(dest)
            shutil.move(str(item), dest)
    report = atomic_write_text(out_dir / "report.md", render_markdown(results, time.perf_counter() - start))
    return report, results


def fmt(value: float, digits: int = 3) -> str:
    """A number for a report table: scientific when small or large."""
    if value == 0 or not math.isfinite(value):
        return str(value)
    if 1e-3 <= abs(value) < 1e4:
        return f"{value:.{digits}g}"
    return f"{value:.{digits - 1}e}"

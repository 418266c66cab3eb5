"""``limbsim study FILE --out DIR`` and ``limbsim study summarize DIR``: studies at scale on Dask."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from typer.core import TyperGroup

from .common import console, fail, output_errors
from .main import app


class _RunByDefault(TyperGroup):
    """``limbsim study FILE …`` means ``limbsim study run FILE …``: any first word not a subcommand is a file."""

    def parse_args(self, ctx, args):
        if args and args[0] not in self.commands and not args[0].startswith("-"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


study_app = typer.Typer(cls=_RunByDefault, no_args_is_help=True,
                        help="Parameter sweeps, populations and Monte Carlo runs on Dask (docs/studies.md): "
                             "`limbsim study FILE --out DIR`, then `limbsim study summarize DIR`.")
app.add_typer(study_app, name="study")


@study_app.command("run")
def run(
    file: Path = typer.Argument(..., help="Study description (TOML, docs/studies.md)."),
    out: Path = typer.Option(..., "--out", help="Output folder; run again into it to resume."),
    scheduler: str = typer.Option("", "--scheduler", help="Address of a running Dask scheduler "
                                  "(tcp://host:8786); default an embedded LocalCluster."),
    workers: int = typer.Option(0, "--workers", help="Worker processes of the embedded cluster "
                                "(default one per core)."),
) -> None:
    """Run (or resume) a study; each finished batch of points is saved at once."""
    from ..study.description import StudyFileError, read_study
    from ..study.runner import StudyFolderError, run_study

    if workers < 0 or (workers and scheduler):
        fail("--workers: a number of processes >= 1 for the embedded cluster (not with --scheduler)")
    try:
        study = read_study(file)
    except (StudyFileError, FileNotFoundError) as exc:
        fail(str(exc))
    progress = Progress(TextColumn(f"{study.name} ({study.task.name})", markup=False), BarColumn(),
                        TextColumn("{task.completed:.0f}/{task.total:.0f} done, {task.fields[failed]} failed, "
                                   "{task.fields[remaining]} remaining, {task.fields[rate]:.3g} points/s",
                                   markup=False), TimeElapsedColumn(), console=console)
    bar = progress.add_task("study", total=1, failed=0, remaining=0, rate=0.0)

    def update(done, failed, total, rate):
        progress.update(bar, completed=done, total=total, failed=failed, remaining=total - done, rate=rate)

    try:
        with output_errors("--out", out), progress:
            report = run_study(study, out, scheduler or None, workers or None, on_progress=update)
    except StudyFolderError as exc:
        fail(f"--out: {exc}")
    except KeyboardInterrupt:
        console.print(f"interrupted: the finished points are saved in {out}; run the same command to resume")
        raise typer.Exit(130)
    if report.existing:
        console.print(f"resumed: {report.existing} of {report.total} points were already done")
    console.print(f"{report.computed} points computed, {report.existing + report.computed} of {report.total} saved "
                  f"in {out}, {report.failed} not ok (status diverged or error)")
    if report.lost:
        console.print("batches the cluster gave up on (run again to retry):\n  " + "\n  ".join(report.lost))
        raise typer.Exit(1)


@study_app.command("summarize")
def summarize(
    folder: Path = typer.Argument(..., help="Output folder of `limbsim study`."),
) -> None:
    """Tables and figures of a study's results: distributions, heat map, motor coverage, Sobol indices."""
    from ..study.summarize import summarize_study

    if not (folder / "study.json").is_file():
        fail(f"{folder}: not a study folder (no study.json): run `limbsim study FILE --out {folder}` first")
    with output_errors("DIR", folder):
        files = summarize_study(folder)
    console.print("wrote " + ", ".join(str(f) for f in files))

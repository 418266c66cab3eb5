"""Helpers shared by the commands: loading robots with clean errors, rich output."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import NoReturn

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

from .. import ModelFileError, load

console = Console()
err_console = Console(stderr=True)


def fail(message: str, code: int = 2) -> NoReturn:
    """Print an error (no traceback) and exit with `code`."""
    # Escaped: messages quote TOML tables such as [robot] and [[frame]], which rich would take for markup.
    err_console.print(f"[bold red]error:[/] {escape(message)}", highlight=False)
    raise typer.Exit(code)


def progress_bar() -> Progress:
    """Progress display of a run that reports its fraction done: step, bar, percentage, time elapsed."""
    return Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                    TimeElapsedColumn(), console=console)


def progress_spinner(transient: bool = False) -> Progress:
    """Progress display of a run that reports its current step by name: spinner, step, time elapsed."""
    return Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(), console=console,
                    transient=transient)


def require_choice(option: str, value: str, choices) -> None:
    """Exit cleanly, naming `option`, unless `value` is one of `choices`."""
    if value not in choices:
        fail(f"{option}: expected one of {', '.join(choices)}, got {value!r}")


@contextmanager
def output_errors(option: str, path) -> Iterator[None]:
    """Turn an OSError raised inside the block into a clean exit naming `option` and `path`.

    Parameters
    ----------
    option : str
        The command-line option that named the output, e.g. ``"--out"``.
    path : str or Path
        The output it named, quoted in the message.
    """
    # One handler for every command: a directory given for a file, a file given for a directory, no permission.
    try:
        yield
    except OSError as exc:
        fail(f"{option} {path}: {exc.strerror or exc}")


def load_robot(name_or_path: str):
    """`limbsim.load`, turning bad files and names into a clean exit."""
    try:
        return load(name_or_path)
    except (ModelFileError, FileNotFoundError) as exc:
        fail(str(exc))

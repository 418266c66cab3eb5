"""Helpers shared by the commands: loading robots with clean errors, rich output."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from contextlib import contextmanager
from typing import NoReturn

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import (BarColumn, Progress, SpinnerColumn, TaskProgressColumn, TextColumn, TimeElapsedColumn,
                           TimeRemainingColumn)
from rich.text import Text

from .. import ModelFileError, load

# C0/C1 control characters but tab and newline (ESC starts ANSI sequences), and the Unicode
# bidirectional controls that can make a name read as another.
_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u200b-\u200f\u202a-\u202e\u2066-\u2069]")


def plain(text: object) -> str:
    r"""`text` with control characters (ANSI escapes, bidi overrides) shown as ``?``: safe for a terminal.

    Examples
    --------
    >>> plain("tip\x1b[2J")
    'tip?[2J'
    """
    return _CONTROL.sub("?", str(text))


def markup_escape(text: object) -> str:
    """`text` made :func:`plain` and escaped for rich markup, to put user strings inside markup."""
    return escape(plain(text))


class PlainConsole(Console):
    """A rich console that prints every string literally.

    Robot names, titles, notes and paths come from files users share: rich must not
    read them as markup (``[/]`` crashed ``info``, ``[red]x`` disguised a name, and
    units such as ``mass [kg]`` vanished) nor as emoji codes, and control characters
    must not reach the terminal. Strings given to ``print``, table cells, headers and
    titles all pass through :meth:`render_str`, so one override covers them.
    """

    def __init__(self, **kwargs):
        super().__init__(markup=False, emoji=False, **kwargs)

    def render_str(self, text: str, **kwargs) -> Text:
        return super().render_str(plain(text), **kwargs)


console = PlainConsole()
err_console = PlainConsole(stderr=True)


def fail(message: str, code: int = 2) -> NoReturn:
    """Print an error (no traceback) and exit with `code`."""
    # Literal: messages quote TOML tables such as [robot] and [[frame]] and names from the file.
    err_console.print(Text.assemble(("error:", "bold red"), " ", plain(message)), highlight=False)
    raise typer.Exit(code)


def progress_bar() -> Progress:
    """Progress display of a run that reports its fraction done: step, bar, percentage, time elapsed and left."""
    return Progress(TextColumn("{task.description}", markup=False), BarColumn(), TaskProgressColumn(),
                    TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(), console=console)


def progress_spinner(transient: bool = False) -> Progress:
    """Progress display of a run that reports its current step by name: spinner, step, time elapsed."""
    return Progress(SpinnerColumn(), TextColumn("{task.description}", markup=False), TimeElapsedColumn(), console=console,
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
        blocking = _file_in_the_way(path) if isinstance(exc, (FileExistsError, NotADirectoryError)) else None
        if blocking is not None:  # mkdir's "File exists" would not say which one
            fail(f"{option} {path}: {blocking} is a file, not a directory")
        fail(f"{option} {path}: {exc.strerror or exc}")


def _file_in_the_way(path) -> Path | None:
    """The first ancestor of `path` (or `path` itself) that exists and is not a directory."""
    path = Path(path)
    for part in reversed([path, *path.parents]):
        if part.exists() and not part.is_dir():
            return part
    return None


def load_robot(name_or_path: str):
    """`limbsim.load`, turning bad files and names into a clean exit."""
    try:
        return load(name_or_path)
    except (ModelFileError, FileNotFoundError, IsADirectoryError) as exc:
        fail(str(exc))

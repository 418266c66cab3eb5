"""Helpers shared by the commands: loading robots with clean errors, rich output."""

from __future__ import annotations

from typing import NoReturn

import typer
from rich.console import Console
from rich.markup import escape

from .. import ModelFileError, load

console = Console()
err_console = Console(stderr=True)


def fail(message: str, code: int = 2) -> NoReturn:
    """Print an error (no traceback) and exit with `code`."""
    # Escaped: messages quote TOML tables such as [robot] and [[frame]], which rich would take for markup.
    err_console.print(f"[bold red]error:[/] {escape(message)}", highlight=False)
    raise typer.Exit(code)


def require_choice(option: str, value: str, choices) -> None:
    """Exit cleanly, naming `option`, unless `value` is one of `choices`."""
    if value not in choices:
        fail(f"{option}: expected one of {', '.join(choices)}, got {value!r}")


def load_robot(name_or_path: str):
    """`limbsim.load`, turning bad files and names into a clean exit."""
    try:
        return load(name_or_path)
    except ModelFileError as exc:
        fail(str(exc))
    except FileNotFoundError as exc:
        fail(str(exc))

"""Writing outputs safely: a file appears whole or not at all."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

import numpy as np

__all__ = ["atomic_path", "atomic_write_text", "format_floats"]


def _current_umask() -> int:
    # The umask can only be read by setting it; done once, at import, so that no write opens
    # a window in which another thread would create files under the temporary umask.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside `target`; rename it onto `target` on success.

    Whatever writes to the yielded path (numpy, matplotlib, a C compiler) leaves
    nothing half written behind if it fails: the temporary file is removed and
    `target` is untouched. The file gets the mode a plain ``open`` would give it
    (0666 less the process umask at import), not ``mkstemp``'s owner-only 0600.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "x.txt"
    >>> with atomic_path(out) as tmp:
    ...     _ = tmp.write_text("hello")
    >>> out.read_text()
    'hello'
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        # mkstemp makes the file owner-only (0600); give it the mode open() would have.
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()


def atomic_write_text(target: str | Path, text: str) -> Path:
    """Write `text` to `target` atomically; returns the target path."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


def format_floats(values) -> str:
    """Numbers as space-separated text that reads back to the same doubles (``%.17g``), for XML exports.

    Examples
    --------
    >>> format_floats([0.1, 2])
    '0.10000000000000001 2'
    >>> format_floats(1.5)
    '1.5'
    """
    return " ".join(f"{float(v):.17g}" for v in np.atleast_1d(values))

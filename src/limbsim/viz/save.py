"""Saving figures: PNG, written atomically, figure closed."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..io import atomic_path  # noqa: E402

__all__ = ["save_figure"]


def save_figure(fig, path: str | Path, dpi: int = 110, **savefig_kwargs) -> Path:
    """Write `fig` to `path` as PNG through a temporary file, then close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path
        Destination; its directory is created if needed.
    dpi : int
    **savefig_kwargs
        Passed to ``Figure.savefig`` (e.g. ``bbox_inches="tight"``).

    Returns
    -------
    Path
        The written file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> fig = plt.figure()
    >>> out = save_figure(fig, pathlib.Path(tempfile.mkdtemp()) / "empty.png")
    >>> out.stat().st_size > 0
    True
    """
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", **savefig_kwargs)
    plt.close(fig)
    return Path(path)

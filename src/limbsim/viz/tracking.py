"""Standard figures of a closed-loop run: references, tracking errors per group, torques.

They follow the theses' figures: the joint set-points (seed 000 Fig. 3.1, seed
002 Fig. 3.4), the tracking error of each finger or arm segment (seed 000
Fig. 3.2 a–c, seed 002 Figs 3.5–3.10) and the joint torques.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..sim.result import SimulationResult  # noqa: E402
from .save import save_figure  # noqa: E402

__all__ = ["joint_groups", "plot_references", "plot_errors", "plot_torques", "save_standard_figures",
           "plot_error_comparison"]


def joint_groups(joint_names: list[str]) -> dict[str, list[int]]:
    """Joints grouped by the prefix before their first underscore (a finger, an arm segment).

    Examples
    --------
    >>> joint_groups(["middle_mcp", "middle_pip", "thumb_cmc"])
    {'middle': [0, 1], 'thumb': [2]}
    """
    groups: dict[str, list[int]] = {}
    for j, name in enumerate(joint_names):
        groups.setdefault(name.split("_")[0], []).append(j)
    return groups


def _grid(count: int, title: str):
    cols = min(3, count)
    rows = -(-count // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.0 * rows), squeeze=False, sharex=True)
    fig.suptitle(title)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    return fig, axes.flat


def _save(fig, path: str | Path) -> Path:
    fig.tight_layout()
    return save_figure(fig, path)


def _group_panels(result: SimulationResult, path: str | Path, title: str, ylabel: str, plot_joint,
                  scientific: bool) -> Path:
    """One panel per joint group, `plot_joint(ax, j)` drawing each joint's curves; writes a PNG."""
    groups = joint_groups(result.joint_names)
    fig, axes = _grid(len(groups), title)
    for ax, (group, joints) in zip(axes, groups.items()):
        for j in joints:
            plot_joint(ax, j)
        ax.set_title(group)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        if scientific:
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_references(result: SimulationResult, path: str | Path) -> Path:
    """Reference (dashed) and measured joint positions per group, in degrees; writes a PNG."""
    def plot_joint(ax, j):
        line, = ax.plot(result.t, np.degrees(result.q[:, j]), label=result.joint_names[j])
        ax.plot(result.t, np.degrees(result.q_ref[:, j]), "--", color=line.get_color(), lw=1)

    return _group_panels(result, path, f"{result.robot}: joint references and positions", "q [°]", plot_joint,
                         scientific=False)


def plot_errors(result: SimulationResult, path: str | Path) -> Path:
    """Tracking error q_ref − q of every joint, one panel per group [rad]; writes a PNG."""
    err = result.error

    def plot_joint(ax, j):
        ax.plot(result.t, err[:, j], label=f"{result.joint_names[j]} (max {np.abs(err[:, j]).max():.2e})")

    controller = result.meta.get("controller_title") or result.meta.get("controller", "")
    return _group_panels(result, path, f"{result.robot}: tracking errors ({controller})",
                         "e [rad]", plot_joint, scientific=True)


def plot_torques(result: SimulationResult, path: str | Path) -> Path:
    """Controller torques per group [N·m]; writes a PNG."""
    def plot_joint(ax, j):
        ax.plot(result.t, result.tau[:, j], label=result.joint_names[j])

    return _group_panels(result, path, f"{result.robot}: joint torques", "τ [N·m]", plot_joint, scientific=True)


def save_standard_figures(result: SimulationResult, out_dir: str | Path, prefix: str = "") -> list[Path]:
    """Write ``<prefix>references.png``, ``<prefix>errors.png`` and ``<prefix>torques.png`` into `out_dir`."""
    out = Path(out_dir)
    return [plot_references(result, out / f"{prefix}references.png"),
            plot_errors(result, out / f"{prefix}errors.png"),
            plot_torques(result, out / f"{prefix}torques.png")]


def plot_error_comparison(rows: dict[str, np.ndarray], joint_names: list[str], path: str | Path,
                          title: str, threshold: float | None = None) -> Path:
    """Maximum |error| per joint of several runs (log scale), one marker series per run; writes a PNG.

    Parameters
    ----------
    rows : dict of str to (n,) ndarray
        Run label → max |e| per joint [rad]; NaN for a run that diverged (not drawn).
    joint_names : list of str
    path : str or Path
    title : str
    threshold : float, optional
        A horizontal reference line (the thesis's value) [rad].
    """
    fig, ax = plt.subplots(figsize=(max(6.0, 0.55 * len(joint_names) + 2), 3.8))
    x = np.arange(len(joint_names))
    for label, values in rows.items():
        values = np.asarray(values, float)
        if np.all(np.isnan(values)):
            label += " (diverged)"
        ax.semilogy(x, np.where(values > 0, values, np.nan), "o-", ms=4, lw=1, label=label)
    if threshold is not None:
        ax.axhline(threshold, color="k", ls="--", lw=1, label=f"thesis {threshold:g} rad")
    ax.set_xticks(x, joint_names, rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("max |e| [rad]")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return _save(fig, path)

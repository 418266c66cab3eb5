"""Figure of grasp-cycle energy: the power trace of one cycle and the energy against the hold time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .save import plt, save_figure

__all__ = ["plot_grasp_energy"]


def plot_grasp_energy(cycles: dict, hold_times, title: str, path: str | Path | None = None):
    """Two panels: battery power along one cycle, and energy per cycle against the hold time T.

    Parameters
    ----------
    cycles : dict of str to callable(T) -> GraspEnergy
        A label (a drive-train variant) → the cycle energy for a hold time T [s]
        (:func:`limbsim.dynamics.grasp_energy.grasp_cycle_energy` with T as its last free argument).
    hold_times : (k,) array_like
        Hold times of the right panel [s]; the left panel shows the cycle of the shortest positive one.
    title : str
    path : str or Path, optional
        Also write the figure here as PNG (and close it).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import limbsim
    >>> from limbsim.dynamics.grasp_energy import grasp_cycle_energy
    >>> hand = limbsim.load("hand9")
    >>> cycle = lambda T: grasp_cycle_energy(hand, hand.q_zero, hand.q_zero + 0.5, 0.5, T, samples=21)
    >>> fig = plot_grasp_energy({"direct": cycle}, [0.0, 1.0], "hand9")
    >>> len(fig.axes)
    2
    """
    hold_times = np.asarray(hold_times, float)
    positive = hold_times[hold_times > 0]
    shown = float(positive.min()) if positive.size else 0.0
    fig, (ax_p, ax_e) = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, cycle in cycles.items():
        one = cycle(shown)
        line, = ax_p.plot(one.t, one.power * 1e3, label=f"{label}: hold {one.hold_power * 1e3:.3g} mW")
        energies = [cycle(float(T)).total for T in hold_times]
        ax_e.plot(hold_times, energies, "o-", color=line.get_color(),
                  label=f"{label}: {energies[-1]:.3g} J at T = {hold_times[-1]:g} s")
    # Motion and hold differ by orders of magnitude: log axes (symlog for the zero hold power).
    ax_p.set_yscale("symlog", linthresh=1e-2)
    ax_e.set_yscale("log")
    ax_p.set_xlabel("t [s] (approach, hold, release)")
    ax_p.set_ylabel("battery power Σ max(V i, 0) [mW]")
    ax_p.set_title(f"one cycle, T = {shown:g} s")
    ax_e.set_xlabel("hold time T [s]")
    ax_e.set_ylabel("energy per grasp cycle [J]")
    ax_e.set_title("energy per cycle against the hold time")
    for ax in (ax_p, ax_e):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig

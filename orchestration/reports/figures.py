"""Figures in the article's style: trajectories in nautical miles, D_s circles at the CPAs.

Figures are made with :func:`new_figure`, matplotlib's object-oriented API without pyplot: no
backend is chosen (a ``Figure`` renders itself with Agg when saved), nothing happens at import,
and a host program's matplotlib backend and figures are never touched.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.patches import Circle

from navgame.models.metrics import closest_approaches
from navgame.models.units import m_to_nm

from ..cosim.recording import Recording
from ..scenario.wiring import OWN

__all__ = ["ALGORITHM_COLOURS", "draw_trajectories", "encounter_limits", "new_figure", "save_figure",
           "style_chart", "trajectory_figure"]

ALGORITHM_COLOURS = {"NG": "tab:green", "G": "tab:red", None: "tab:blue"}


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize, **subplots) -> tuple:
    """A figure and its axes (``Figure.subplots``), outside pyplot: no backend is chosen, no
    window can open, and a host program's matplotlib state is left alone."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **subplots)


def encounter_limits(recording: Recording, target_names: list[str], margin_nm: float = 1.5):
    """Axis limits (nm) around the own track and the targets' initial positions: the article's
    figures show the encounter area, not where every target ends up after the run."""
    east = [m_to_nm(recording.column(f"{OWN}.east"))]
    north = [m_to_nm(recording.column(f"{OWN}.north"))]
    east += [m_to_nm(recording.column(f"{n}.east")[:1]) for n in target_names]
    north += [m_to_nm(recording.column(f"{n}.north")[:1]) for n in target_names]
    east, north = np.concatenate(east), np.concatenate(north)
    return ((east.min() - margin_nm, east.max() + margin_nm),
            (north.min() - margin_nm, north.max() + margin_nm))


def draw_trajectories(ax, recording: Recording, target_names: list[str], safe_distance_nm: float,
                      colour: str = "tab:blue", label: str = "own ship", show_targets: bool = True,
                      linestyle: str = "-", linewidth: float = 1.8, alpha: float = 1.0):
    """Own track, target tracks and D_s circles around the targets at their closest approach
    (``show_targets=False``: the own track alone, e.g. the other seeds drawn faint)."""
    own_n = m_to_nm(recording.column(f"{OWN}.north"))
    own_e = m_to_nm(recording.column(f"{OWN}.east"))
    ax.plot(own_e, own_n, color=colour, lw=linewidth, label=label, ls=linestyle, alpha=alpha)
    ax.plot(own_e[0], own_n[0], "o", color=colour, ms=4)
    if not show_targets:
        return
    tn = np.column_stack([m_to_nm(recording.column(f"{n}.north")) for n in target_names])
    te = np.column_stack([m_to_nm(recording.column(f"{n}.east")) for n in target_names])
    _, idx = closest_approaches(own_n, own_e, tn, te)
    for k, name in enumerate(target_names):
        ax.plot(te[:, k], tn[:, k], color="0.45", lw=0.9)
        ax.plot(te[0, k], tn[0, k], "s", color="0.3", ms=3)
        ax.annotate(str(k + 1), (te[0, k], tn[0, k]), fontsize=7, xytext=(3, 3),
                    textcoords="offset points")
        i = idx[k]
        ax.add_patch(Circle((te[i, k], tn[i, k]), safe_distance_nm, fill=False,
                                color="0.6", lw=0.6, ls="--"))
        ax.plot([own_e[i], te[i, k]], [own_n[i], tn[i, k]], color=colour, lw=0.5, alpha=0.6)


def trajectory_figure(path: Path, recording: Recording, target_names: list[str], title: str,
                      safe_distance_nm: float, algorithm: str | None = None) -> None:
    fig, ax = new_figure(figsize=(7, 7))
    draw_trajectories(ax, recording, target_names, safe_distance_nm,
                      colour=ALGORITHM_COLOURS.get(algorithm, "tab:blue"),
                      label=f"own ship ({algorithm})" if algorithm else "own ship")
    ax.set_title(title, fontsize=9)
    style_chart(ax, recording, target_names)
    ax.legend(loc="best", fontsize=8)
    save_figure(fig, path)


def style_chart(ax, recording: Recording, target_names: list[str]) -> None:
    """Encounter-area limits, equal scale, nm axes and grid: the article's chart style."""
    xlim, ylim = encounter_limits(recording, target_names)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("east (nm)")
    ax.set_ylabel("north (nm)")
    ax.grid(True, lw=0.3)


def save_figure(fig, path: Path) -> None:
    """Save atomically: to a temporary name, then renamed into place."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=130, bbox_inches="tight")
    tmp.replace(path)

"""The GA's and Drake's figures: fitness over generations, strips of a simulated trial."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from fsa_evolve.figures import pyplot as _pyplot, save_figure as _save


def plot_fitness(history: Sequence[dict[str, Any]], out: str | Path, *, title: str = "") -> Path:
    """Best, mean and best-so-far fitness per generation (minimised), with the size of the best."""
    plt = _pyplot()
    gens = [row["generation"] for row in history]
    fig, (ax, ax_size) = plt.subplots(2, 1, figsize=(7, 5), sharex=True,
                                      gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(gens, [row["mean"] for row in history], label="mean", color="#90a4ae")
    ax.plot(gens, [row["best"] for row in history], label="generation best", color="#1565c0")
    ax.plot(gens, [row["best_so_far"] for row in history], label="best so far", color="#2e7d32",
            linestyle="--")
    ax.set_ylabel("fitness (lower is better)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    ax_size.plot(gens, [row["best_size"] for row in history], color="#6a1b9a")
    ax_size.set_ylabel("states")
    ax_size.set_xlabel("generation")
    ax_size.grid(alpha=0.3)
    return _save(fig, out, dpi=110)


def draw_strip(frames: Sequence[dict[str, Any]], out: str | Path, *, table_height: float, table_near_x: float,
               title: str = "") -> Path:
    """Side (x-z) and top (x-y) views of a manipulation trial, one column per moment.

    Each frame: ``t``, ``tool`` (x, y, z), ``tool_axis`` (the approach direction) and
    ``boxes``: name -> ((x, y, z) centre, (depth, width, height), tilt in radians).
    """
    plt = _pyplot()
    from matplotlib.patches import Rectangle

    colours = ["#1565c0", "#ef6c00", "#2e7d32", "#6a1b9a"]
    fig, axes = plt.subplots(2, len(frames), figsize=(2.1 * len(frames), 4.6), squeeze=False)
    centre = np.mean([p for frame in frames for p, _, _ in frame["boxes"].values()], axis=0)  # one view for all
    for col, frame in enumerate(frames):
        side, top = axes[0][col], axes[1][col]
        side.axhline(table_height, color="#8d6e63", linewidth=3)
        side.axvline(table_near_x, ymax=0.2, color="#8d6e63", linewidth=1)
        for k, (name, (p, size, tilt)) in enumerate(frame["boxes"].items()):
            colour = colours[k % len(colours)]
            side.add_patch(Rectangle((p[0] - size[0] / 2, p[2] - size[2] / 2), size[0], size[2],
                                     angle=0.0 if tilt < 0.3 else 90.0, rotation_point="center",
                                     color=colour, alpha=0.8))
            top.add_patch(Rectangle((p[0] - size[0] / 2, p[1] - size[1] / 2), size[0], size[1], color=colour,
                                    alpha=0.8, label=name))
        tool, axis = frame["tool"], frame["tool_axis"]
        for ax, (i, j) in ((side, (0, 2)), (top, (0, 1))):
            ax.plot([tool[i] - 0.08 * axis[i], tool[i]], [tool[j] - 0.08 * axis[j], tool[j]], color="#212121",
                    linewidth=3)
            ax.plot(tool[i], tool[j], "o", color="#c62828", markersize=4)
        side.set_xlim(centre[0] - 0.25, centre[0] + 0.25)
        side.set_ylim(table_height - 0.1, table_height + 0.35)
        top.set_xlim(centre[0] - 0.25, centre[0] + 0.25)
        top.set_ylim(centre[1] - 0.25, centre[1] + 0.25)
        for ax in (side, top):
            ax.set_aspect("equal")
            ax.tick_params(labelsize=6)
        side.set_title(f"t = {frame['t']:.1f} s", fontsize=8)
    axes[0][0].set_ylabel("side: z (m)", fontsize=8)
    axes[1][0].set_ylabel("top: y (m)", fontsize=8)
    fig.suptitle(title, fontsize=10)
    return _save(fig, out, dpi=100)

"""The GA's and Drake's figures: fitness over generations, strips of a simulated trial."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from fsa_evolve.figures import pyplot as _pyplot, save_figure as _save


def plot_fitness(history: Sequence[dict[str, Any]], out: str | Path, *, title: str = "") -> Path:
    """Fitness per generation (minimised: the mean, the generation's best and the best so far,
    each a mean over that generation's few noisy trials); what the best so far really does,
    re-tested on the run's fixed held-out scenarios, with its 95 % interval (when the run
    recorded it); and the size of the generation's best."""
    plt = _pyplot()
    gens = [row["generation"] for row in history]
    held = [row for row in history if "holdout" in row]
    rows = 3 if held else 2
    fig, axes = plt.subplots(rows, 1, figsize=(7, 7 if held else 5), sharex=True,
                             gridspec_kw={"height_ratios": [3, 2, 1] if held else [3, 1]})
    ax, ax_size = axes[0], axes[-1]
    trials = history[0].get("episodes", 0) // max(history[0].get("evaluations", 1), 1) if history else 0
    noisy = f"its {trials} trials" if trials else "its trials"
    ax.plot(gens, [row["mean"] for row in history], label="population mean", color="#90a4ae")
    ax.plot(gens, [row["best"] for row in history], label=f"generation best ({noisy})", color="#1565c0")
    ax.plot(gens, [row["best_so_far"] for row in history], label="best so far (its best score: luck included)",
            color="#2e7d32", linestyle="--")
    ax.set_ylabel("fitness (lower is better)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if held:
        ax_held = axes[1]
        g = [row["generation"] for row in held]
        rate = [100 * row["holdout"]["success_rate"] for row in held]
        low = [100 * row["holdout"]["success_rate_ci95"][0] for row in held]
        high = [100 * row["holdout"]["success_rate_ci95"][1] for row in held]
        n = held[-1]["holdout"]["trials"]
        ax_held.fill_between(g, low, high, color="#a5d6a7", alpha=0.6, step="post", label="95 % interval")
        ax_held.step(g, rate, where="post", color="#2e7d32", marker="o", markersize=3,
                     label=f"best so far, re-tested on {n} fixed held-out scenarios")
        labelled = set()
        for row in history:
            if "stop_test" in row:
                t = row["stop_test"]
                label = (f"stop test passed ({t['trials']} fresh scenarios)" if t["passed"]
                         else "stop test failed (rate on its fresh scenarios)")
                ax_held.plot([row["generation"]], [100 * t["success_rate"]], marker="^" if t["passed"] else "v",
                             color="#1565c0" if t["passed"] else "#c62828", markersize=6, linestyle="none",
                             label=None if t["passed"] in labelled else label)
                labelled.add(t["passed"])
        ax_held.set_ylim(-2, 102)
        ax_held.set_ylabel("success (%)")
        ax_held.grid(alpha=0.3)
        ax_held.legend(fontsize=8, loc="lower right")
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

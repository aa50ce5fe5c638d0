"""Figures of the swarm experiments: the paper's Fig. 2(d) and arena snapshots, as PNG."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from fsa_evolve.figures import pyplot as _pyplot, save_figure as _save
from fsa_evolve.swarm.arena import ArenaConfig


def _moving_mean(series: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over ``window`` samples of each row, ignoring NaN."""
    ok = ~np.isnan(series)
    total = np.cumsum(np.where(ok, series, 0.0), axis=1)
    count = np.cumsum(ok, axis=1)
    total[:, window:] = total[:, window:] - total[:, :-window]
    count[:, window:] = count[:, window:] - count[:, :-window]
    with np.errstate(all="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def plot_swarm_fitness(exp: Any, out: str | Path) -> Path:
    """Mean fitness of all robots and of the unclustered ones over time, averaged over the
    last 30 s (one halving period) so the halving's saw-tooth does not hide the trend; mean
    over runs with the runs' 10-90 % band; the clustered share below."""
    plt = _pyplot()
    minutes = exp.times / 60.0
    step = float(exp.times[1] - exp.times[0]) if len(exp.times) > 1 else 1.0
    window = max(1, int(round(exp.config.halving_period / step)))
    fig, (ax, ax_c) = plt.subplots(2, 1, figsize=(7, 5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for series, label, colour, style in ((exp.mean_fitness, "all robots", "#546e7a", ":"),
                                         (exp.mean_fitness_unclustered, "unclustered robots", "#1565c0", "-")):
        smooth = _moving_mean(np.asarray(series, dtype=float), window)
        with np.errstate(all="ignore"):
            mean = np.nanmean(smooth, axis=0)
            if len(series) > 1:
                lo, hi = np.nanpercentile(smooth, [10, 90], axis=0)
                ax.fill_between(minutes, lo, hi, color=colour, alpha=0.15, linewidth=0)
        ax.plot(minutes, mean, style, color=colour, label=label)
    ax.set_ylabel("fitness, mean of the last 30 s")
    ax.set_title(f"{len(exp.facts)} run(s), {exp.facts[0]['robots']} robots, reduction: {exp.config.reduction}")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left")
    ax_c.plot(minutes, exp.clustered.mean(axis=0), color="#c62828")
    ax_c.set_ylabel("clustered")
    ax_c.set_ylim(0, 1)
    ax_c.set_xlabel("minutes")
    ax_c.grid(alpha=0.3)
    return _save(fig, out, dpi=110)


def plot_arena(arena: ArenaConfig, poses: np.ndarray, clustered: Sequence[bool], out: str | Path,
               title: str = "") -> Path:
    """Top view: the walls, pillars, and each robot as a 3 x 3 cm square with a heading tick;
    clustered robots in red."""
    plt = _pyplot()
    from matplotlib.patches import Circle, Polygon, Rectangle

    aspect = arena.length / arena.width
    fig, ax = plt.subplots(figsize=(3.2 + 0.4, 3.2 * aspect))
    ax.add_patch(Rectangle((0, 0), arena.width, arena.length, fill=False, linewidth=2, color="#37474f"))
    for x, y, r in arena.pillars:
        ax.add_patch(Circle((x, y), r, color="#78909c"))
    half = arena.body_radius * 0.94
    for (x, y, theta), stuck in zip(poses, clustered):
        c, s = math.cos(theta), math.sin(theta)
        corners = [(x + c * u - s * v, y + s * u + c * v) for u, v in ((half, half), (-half, half),
                                                                     (-half, -half), (half, -half))]
        colour = "#c62828" if stuck else "#1565c0"
        ax.add_patch(Polygon(corners, closed=True, color=colour, alpha=0.85))
        ax.plot([x, x + 1.6 * half * c], [y, y + 1.6 * half * s], color="white", linewidth=1)
    ax.set_xlim(-0.02, arena.width + 0.02)
    ax.set_ylim(-0.02, arena.length + 0.02)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    n = int(np.sum(clustered))
    ax.set_title(f"{title}\n{len(poses)} robots, {n} clustered (red)", fontsize=9)
    return _save(fig, out, dpi=110)

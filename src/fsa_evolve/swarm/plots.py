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


COLOUR_BY = ("fitness", "automaton")


def animate_run(run: Any, out: str | Path, *, colour: str = "fitness", speed: float = 60.0, fps: int = 10,
                dpi: int = 90) -> Path:
    """An animated GIF of a run (a ``SwarmRun``): the arena from above, each robot a disc with
    its heading, coloured by its fitness (a colour bar) or by the automaton it runs (one colour
    per automaton, in order of first appearance); a grey line joins two robots while one sends
    its phenome to the other, a red ring marks a robot touching a wall, a pillar or a robot.
    ``speed``: simulated seconds per second of animation; at ``fps`` frames per second."""
    if colour not in COLOUR_BY:
        raise ValueError(f"colour by {colour!r}: one of {', '.join(COLOUR_BY)}")
    plt = _pyplot()
    from matplotlib import animation, cm, colors
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle, Rectangle

    from fsa_evolve.atomic import write_atomic

    arena = run.config.arena
    period = float(run.times[1] - run.times[0]) if len(run.times) > 1 else 1.0
    step = max(1, int(round(speed / fps / period)))
    frames = list(range(0, len(run.times), step))
    if frames[-1] != len(run.times) - 1:
        frames.append(len(run.times) - 1)
    aspect = arena.length / arena.width
    fig, ax = plt.subplots(figsize=(4.6, 3.4 * aspect + 0.6))
    ax.add_patch(Rectangle((0, 0), arena.width, arena.length, fill=False, linewidth=2, color="#37474f"))
    for x, y, r in arena.pillars:
        ax.add_patch(Circle((x, y), r, color="#78909c"))
    ax.set_xlim(-0.02, arena.width + 0.02)
    ax.set_ylim(-0.02, arena.length + 0.02)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    size = (72 * 2 * arena.body_radius * fig.get_size_inches()[0] * 0.62 / (arena.width + 0.04)) ** 2
    if colour == "fitness":
        low, high = float(run.fitness.min()), float(run.fitness.max())
        norm = colors.Normalize(vmin=min(low, 0.0), vmax=max(high, low + 1.0))
        cmap = plt.get_cmap("viridis")
        fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.8, label="fitness")

        def shade(k: int) -> np.ndarray:
            return cmap(norm(run.fitness[k]))
    else:
        palette = plt.get_cmap("tab20")

        def shade(k: int) -> np.ndarray:
            return palette(run.automaton[k] % 20)
    links = LineCollection([], colors="#9e9e9e", linewidths=1.5, zorder=2)
    ax.add_collection(links)
    bodies = ax.scatter(run.x[0], run.y[0], s=size, c=shade(0), zorder=3, edgecolors="none")
    rings = ax.scatter([], [], s=size * 2.2, facecolors="none", edgecolors="#d50000", linewidths=1.2, zorder=4)
    heads = ax.quiver(run.x[0], run.y[0], np.cos(run.theta[0]), np.sin(run.theta[0]), color="white", zorder=5,
                      scale=1 / (1.6 * arena.body_radius), scale_units="xy", width=0.004, headwidth=1, headlength=0)
    title = ax.set_title("", fontsize=9)

    def draw(k: int) -> tuple:
        xy = np.column_stack([run.x[k], run.y[k]])
        bodies.set_offsets(xy)
        bodies.set_color(shade(k))
        heads.set_offsets(xy)
        heads.set_UVC(np.cos(run.theta[k]), np.sin(run.theta[k]))
        touch = run.touching[k] if run.touching is not None else np.zeros(len(xy), dtype=bool)
        rings.set_offsets(xy[touch] if touch.any() else np.zeros((0, 2)))
        pairs = run.links[k] if run.links else np.zeros((0, 2), dtype=int)
        links.set_segments([[xy[i], xy[j]] for i, j in pairs])
        distinct = len(set(run.automaton[k].tolist())) if run.automaton is not None else 0
        title.set_text(f"run {run.run}, t = {run.times[k] / 60:5.1f} min ({speed:g}x): {len(pairs)} link(s), "
                       f"{int(touch.sum())} touching, {distinct} automata")
        return bodies, heads, rings, links, title

    movie = animation.FuncAnimation(fig, draw, frames=frames, blit=False)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    temp = out.with_name(f".{out.name}.partial.gif")
    try:
        movie.save(temp, writer=animation.PillowWriter(fps=fps), dpi=dpi)
        write_atomic(out, temp.read_bytes())
    finally:
        plt.close(fig)
        temp.unlink(missing_ok=True)
    return out

"""Figures as PNG files (matplotlib without a screen)."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any, Sequence

from fsa_evolve.atomic import write_atomic


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    write_atomic(out, buffer.getvalue())
    return Path(out)

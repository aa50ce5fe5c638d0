"""Figures as PNG files: matplotlib without a screen, written atomically (shared by every part)."""

from __future__ import annotations

import io
from pathlib import Path

from fsa_evolve.atomic import write_atomic


def pyplot():
    """matplotlib.pyplot on the Agg backend, imported on first use (a run without figures
    never loads it)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, out: str | Path, *, dpi: int) -> Path:
    """Lay out, write atomically as PNG, and close the figure."""
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    pyplot().close(fig)
    write_atomic(out, buffer.getvalue())
    return Path(out)

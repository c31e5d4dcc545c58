"""Plotting layer (matplotlib).  Reads result objects; compute modules never import this.

Figures are written as PDF with TrueType fonts (``pdf.fonttype = 42``, journals reject
Type 3) and as PNG for quick looks.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

plt.rcParams.update({
    "pdf.fonttype": 42, "ps.fonttype": 42, "figure.dpi": 110, "savefig.dpi": 150,
    "axes.grid": True, "grid.alpha": 0.3, "font.size": 9, "legend.fontsize": 8,
    "figure.constrained_layout.use": True,
})

STABLE = dict(color="tab:blue", lw=1.6)
UNSTABLE = dict(color="tab:red", lw=1.2, ls="--")


def save_figure(fig, stem: Path) -> list[Path]:
    """Save ``fig`` as ``stem.pdf`` and ``stem.png`` and close it."""
    stem = Path(stem)
    paths = [stem.with_suffix(".pdf"), stem.with_suffix(".png")]
    for p in paths:
        fig.savefig(p)
    plt.close(fig)
    return paths


def figure(nrows: int = 1, ncols: int = 1, width: float = 6.4, height: float = 3.6,
           **kw):
    """A new figure and axes array."""
    return plt.subplots(nrows, ncols, figsize=(width, height), squeeze=False, **kw)

"""What every figure shares: headless Matplotlib, one resolution, one way to save.

Every figure function of :mod:`granwave.figures` writes one PNG and returns its path. ``DPI``
here is the resolution of every figure written (change it before calling, e.g. for small PNGs
in docs).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

DPI = 130


def save(fig: plt.Figure, path: Path) -> Path:
    """Write ``fig`` to ``path`` (creating its directory) at :data:`DPI` and close it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path

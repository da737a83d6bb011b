"""What a laboratory's instruments would record, against time: the force on a wall
(``wall.csv``) and the sensor beads' readings (``sensors.csv``), for chains and packings."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from granwave.core.wall import WallRecord
from granwave.figures.common import save


def wall_force(wall: WallRecord, path: Path, title: str = "Force on the wall") -> Path:
    """The wall's force against time, with its peak and the impulse it took."""
    fig, ax = plt.subplots(figsize=(6, 3.6))
    t = wall.times * 1e6
    ax.plot(t, wall.force, color="C3")
    k = int(np.argmax(wall.force))
    ax.plot(t[k], wall.force[k], "o", color="C3",
            label=f"peak {wall.force[k]:.4g} N at {t[k]:.4g} us")
    ax.set(xlabel="time (us)", ylabel="force on the wall (N)",
           title=f"{title} (impulse {wall.impulse:.4g} N s, dissipated {wall.dissipated:.3g} J)")
    ax.legend(fontsize=8)
    return save(fig, path)


def sensor_traces(times: NDArray[np.float64], columns: Sequence[str],
                  values: NDArray[np.float64], path: Path,
                  title: str = "Sensor beads") -> Path:
    """Each column of ``sensors.csv`` (N) against time, one line per column."""
    fig, ax = plt.subplots(figsize=(6, 3.6))
    t = np.asarray(times) * 1e6
    for j, name in enumerate(columns):
        ax.plot(t, np.asarray(values)[:, j], label=name)
    ax.set(xlabel="time (us)", ylabel="reading (N)", title=title)
    ax.legend(fontsize=8, ncol=2)
    return save(fig, path)

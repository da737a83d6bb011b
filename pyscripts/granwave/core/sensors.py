"""Sensor beads (issue 13, item 5): the list of atom IDs and the writer of ``sensors.csv``.

``sensors.csv`` holds ``time_s`` and then the sensors' columns (``bead_ID`` for a chain,
``fx_ID,fy_ID`` for a packing), in N, one row per sample; floats as ``repr`` (they read back
exactly), as in :mod:`granwave.core.tables`.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray


def parse_sensor_ids(text: str) -> list[int]:
    """The atom IDs of ``--sensors ID,ID,...``: positive integers, each once, in their order.

    Raises
    ------
    ValueError
        For an empty list, an empty item, an item that is not a positive integer, or an ID
        given twice (the message names it).
    """
    items = text.split(",")
    ids: list[int] = []
    for item in items:
        s = item.strip()
        if not s.isdigit() or int(s) < 1:
            raise ValueError(f"--sensors takes atom IDs (positive integers) separated by "
                             f"commas, e.g. 5,10; got {s!r} in {text!r}")
        if int(s) in ids:
            raise ValueError(f"--sensors names atom {int(s)} twice in {text!r}")
        ids.append(int(s))
    return ids


def write_sensors(path: str | Path, times: NDArray[np.float64], columns: Sequence[str],
                  values: NDArray[np.float64]) -> Path:
    """Write ``sensors.csv``: ``time_s``, then ``columns``; ``values`` has shape
    (samples, len(columns)) (N)."""
    values = np.asarray(values, dtype=np.float64)
    if values.shape != (len(times), len(columns)):
        raise ValueError(f"{values.shape} sensor values for {len(times)} samples of "
                         f"{len(columns)} columns")
    path = Path(path)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", *columns])
        for t, row in zip(times, values, strict=True):
            w.writerow([repr(float(t)), *(repr(float(v)) for v in row)])
    return path

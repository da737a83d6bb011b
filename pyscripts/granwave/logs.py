"""Parse LAMMPS screen or log output."""

from __future__ import annotations


def parse_thermo(text: str) -> dict[str, list[float]]:
    """Return the columns of the last thermo block in LAMMPS output.

    Parameters
    ----------
    text : str
        Screen output or the contents of a log file.

    Returns
    -------
    dict of str to list of float
        One list per thermo column, keyed by the column header.

    Raises
    ------
    ValueError
        If the text holds no thermo block.
    """
    lines = text.splitlines()
    starts = [k for k, line in enumerate(lines) if line.split()[:1] == ["Step"]]
    if not starts:
        raise ValueError("no thermo output found")
    header = lines[starts[-1]].split()
    cols: dict[str, list[float]] = {h: [] for h in header}
    for line in lines[starts[-1] + 1 :]:
        parts = line.split()
        if len(parts) != len(header):
            break
        try:
            values = [float(p) for p in parts]
        except ValueError:
            break
        for h, v in zip(header, values, strict=True):
            cols[h].append(v)
    return cols

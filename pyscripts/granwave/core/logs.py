"""Parse LAMMPS screen or log output."""

from __future__ import annotations


def _blocks(lines: list[str]) -> list[tuple[list[str], list[list[float]]]]:
    """Every thermo block: its header and its numeric rows."""
    blocks = []
    for k, line in enumerate(lines):
        if line.split()[:1] != ["Step"]:
            continue
        header = line.split()
        rows: list[list[float]] = []
        for row in lines[k + 1 :]:
            parts = row.split()
            if len(parts) != len(header):
                break
            try:
                rows.append([float(p) for p in parts])
            except ValueError:
                break
        blocks.append((header, rows))
    return blocks


def parse_thermo(text: str, last_only: bool = True) -> dict[str, list[float]]:
    """Return thermo columns from LAMMPS output.

    Parameters
    ----------
    text : str
        Screen output or the contents of a log file.
    last_only : bool
        Only the last thermo block (the last ``run``); if False, all blocks with the same
        columns joined in order, each step kept once (consecutive runs repeat their boundary).

    Returns
    -------
    dict of str to list of float
        One list per thermo column, keyed by the column header.

    Raises
    ------
    ValueError
        If the text holds no thermo block.
    """
    blocks = _blocks(text.splitlines())
    if not blocks:
        raise ValueError("no thermo output found")
    header = blocks[-1][0]
    chosen = [blocks[-1]] if last_only else [b for b in blocks if b[0] == header]
    cols: dict[str, list[float]] = {h: [] for h in header}
    last_step: float | None = None
    for _, rows in chosen:
        for values in rows:
            if last_step is not None and values[0] <= last_step:
                continue
            last_step = values[0]
            for h, v in zip(header, values, strict=True):
                cols[h].append(v)
    return cols

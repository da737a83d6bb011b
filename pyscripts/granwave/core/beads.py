"""Beads of more than one kind: the one reader of beads files and materials files, and the
atom types LAMMPS gives their materials (docs/materials.md, "Beads files and materials files").

Both files are CSV with a header and one row per bead. The first column is the key (``radius``
for a chain's beads file, ``id`` for a packing's materials file); the material is either a name
of :data:`granwave.core.material.MATERIALS` (column ``material``) or its four properties
(columns ``E,nu,sigma_y,density``, SI units). The header fixes the form for every row: a file
with both forms, or with neither, is refused (one form per file, so that a blank cell never
silently means "the other form").
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

from granwave.core.material import Material, material

# the columns of a material given by its properties, in Material's order (density is rho)
PROPERTY_COLUMNS = ("E", "nu", "sigma_y", "density")


class Bead(NamedTuple):
    """One bead of a chain: its radius (m) and material."""

    radius: float
    material: Material


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{what}: expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"{what}: expected a finite number, got {text!r}")
    return value


def read_rows(path: str | Path, key: str) -> list[tuple[str, Material]]:
    """The rows of a beads or materials file: each row's ``key`` cell (text) and its Material.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    key : str
        The key column (``radius`` or ``id``), which must be in the header.

    Raises
    ------
    ValueError
        Naming the file, the row and the value: a missing file, a header without ``key`` or
        with neither (or both) of ``material`` and ``E,nu,sigma_y,density``, an unknown column,
        a row of the wrong length, an unknown material (listing the names), a bad number, a
        property out of range (e.g. nu >= 0.5), or no rows.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{key == 'radius' and 'beads' or 'materials'} file {str(p)!r} "
                         "does not exist")
    with open(p, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    if not rows:
        raise ValueError(f"{p}: empty file; expected a header ({key} and material, or {key} "
                         f"and {','.join(PROPERTY_COLUMNS)}) and one row per bead")
    header = [c.strip() for c in rows[0]]
    named = "material" in header
    props = [c for c in PROPERTY_COLUMNS if c in header]
    allowed = [key, "material"] if named else [key, *PROPERTY_COLUMNS]
    if key not in header:
        raise ValueError(f"{p}: the header {','.join(header)} has no column {key!r}; expected "
                         f"{key},material or {key},{','.join(PROPERTY_COLUMNS)}")
    if named and props:
        raise ValueError(f"{p}: the header gives both material and {','.join(props)}; a file "
                         f"takes one form: {key},material or {key},{','.join(PROPERTY_COLUMNS)}")
    if not named and len(props) < len(PROPERTY_COLUMNS):
        missing = [c for c in PROPERTY_COLUMNS if c not in header]
        raise ValueError(f"{p}: the header {','.join(header)} misses column(s) "
                         f"{','.join(missing)}; expected {key},material or "
                         f"{key},{','.join(PROPERTY_COLUMNS)}")
    unknown = [c for c in header if c not in allowed]
    if unknown or len(set(header)) != len(header):
        raise ValueError(f"{p}: unexpected or repeated column(s) in the header "
                         f"{','.join(header)}: expected {','.join(allowed)}")
    if len(rows) == 1:
        raise ValueError(f"{p}: no rows after the header; expected one row per bead")
    out = []
    for line, row in enumerate(rows[1:], start=2):
        cells = dict(zip(header, (c.strip() for c in row), strict=False))
        if len(row) != len(header):
            raise ValueError(f"{p}, line {line}: {len(row)} values for the {len(header)} "
                             f"columns {','.join(header)}")
        where = f"{p}, line {line}"
        if named:
            try:
                m = material(cells["material"])
            except ValueError as exc:
                raise ValueError(f"{where}: {exc}") from None
        else:
            values = {c: _number(cells[c], f"{where}, column {c}") for c in PROPERTY_COLUMNS}
            try:
                m = Material(E=values["E"], nu=values["nu"], sigma_y=values["sigma_y"],
                             rho=values["density"])
            except ValueError as exc:
                raise ValueError(f"{where}: {exc}") from None
        out.append((cells[key], m))
    return out


def read_beads(path: str | Path) -> tuple[Bead, ...]:
    """A chain's beads file: one :class:`Bead` per row, bead 1 (the loaded end) first.

    Raises
    ------
    ValueError
        As :func:`read_rows`, and for a radius that is not a number > 0 (m).
    """
    beads = []
    for line, (text, m) in enumerate(read_rows(path, "radius"), start=2):
        r = _number(text, f"{path}, line {line}, column radius")
        if not r > 0:
            raise ValueError(f"{path}, line {line}, column radius: a radius must be > 0 (m), "
                             f"got {text!r}")
        beads.append(Bead(r, m))
    return tuple(beads)


def read_materials(path: str | Path) -> dict[int, Material]:
    """A packing's materials file: the Material of each atom ID it names.

    Raises
    ------
    ValueError
        As :func:`read_rows`, and for an ID that is not an integer >= 1 or is given twice.
    """
    out: dict[int, Material] = {}
    for line, (text, m) in enumerate(read_rows(path, "id"), start=2):
        if not text.isdigit() or int(text) < 1:
            raise ValueError(f"{path}, line {line}, column id: an atom ID is an integer >= 1, "
                             f"got {text!r}")
        if int(text) in out:
            raise ValueError(f"{path}, line {line}: atom ID {int(text)} is given twice")
        out[int(text)] = m
    return out


def check_ids(ids: Sequence[int], grains: int, what: str = "materials file") -> None:
    """Refuse atom IDs outside a packing's 1..grains (the IDs of ``atoms.csv``), naming them."""
    outside = sorted(i for i in ids if not 1 <= i <= grains)
    if outside:
        shown = ", ".join(str(i) for i in outside[:10]) + (", ..." if len(outside) > 10 else "")
        raise ValueError(f"the {what} names atom ID(s) {shown} outside the packing: its beads "
                         f"are 1..{grains} (the IDs of atoms.csv)")


def distinct(materials: Sequence[Material]) -> list[Material]:
    """The distinct materials, in order of first appearance: atom type k + 1 is entry k."""
    out: list[Material] = []
    for m in materials:
        if m not in out:
            out.append(m)
    return out


def pair_coeff_args(m: Material, model: str) -> str:
    """The arguments of ``pair_coeff I I`` (gran/ep) for beads of ``m``: ``model E nu
    [sigma_y]`` (hertz takes no sigma_y), each number exact (``repr``)."""
    args = [model, repr(float(m.E)), repr(float(m.nu))]
    if model != "hertz":
        args.append(repr(float(m.sigma_y)))
    return " ".join(args)

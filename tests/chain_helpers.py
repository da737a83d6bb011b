"""Helpers for tests that need more control over a bead chain than ``inputs/chain.in`` gives.

:func:`chain_state` repeats the commands of ``inputs/chain.in`` that build the chain (units,
lattice, atoms, pair style); instead of the force pulse, bead 1 (a lighter striker by default)
starts with speed ``v0`` toward the chain;
:func:`chain_dynamics` holds what a restart file does not store (neighbor settings, time step,
fixes, computes, thermo, dumps), so that the same lines can follow ``read_restart``.
The parsers turn the ``dump local`` / ``dump custom`` files these commands write, read by the
package's readers (:mod:`granwave.core.dumps`), into the dictionaries the tests compare.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from granwave.core.dumps import read_atoms as dump_atoms
from granwave.core.dumps import read_local
from tests.conftest import BRASS

FloatArray = npt.NDArray[np.float64]
ContactRows = dict[tuple[int, int], FloatArray]

# columns of the per-contact dump after the two atom IDs: p1 .. p5 of compute pair/local
CONTACT_COLUMNS = ("overlap", "alpha_max", "force", "dissipated", "alpha_r")
# columns of the per-atom dump after the atom ID
ATOM_COLUMNS = ("x", "y", "z", "vx", "vy", "vz")


@dataclass(frozen=True)
class Chain:
    """A chain of ``n`` beads along x, initially just touching (as in ``inputs/chain.in``)."""

    n: int = 16
    radius: float = BRASS["R"]
    rho: float = BRASS["rho"]
    e_mod: float = BRASS["E"]
    nu: float = BRASS["nu"]
    sigma_y: float = BRASS["sigma_y"]
    model: str = "pag"
    pag_form: str = "printed"
    v0: float = 10.0  # initial speed of bead 1 toward the chain (m/s)
    # density of bead 1: a light striker bounces back, so its contact yields and then separates
    # while the wave goes on yielding contacts down the chain; None: the beads' density
    striker_rho: float | None = BRASS["rho"] / 4
    dt: float = 5e-9  # time step (s), as in inputs/chain.in
    options: str = ""  # further pair_style gran/ep keywords, e.g. "thornton_pressure sigma_y"
    drift: float = 0.0  # speed (m/s) added to every bead, so that the whole chain moves along x
    # fixed x extent of the box in bead spacings (boundary f); None: shrink-wrapped as chain.in
    x_box: tuple[float, float] | None = None

    def pair_commands(self) -> str:
        if self.model == "hertz":
            return (
                f"pair_style gran/ep {self.options}\npair_coeff 1 1 hertz {self.e_mod} {self.nu}\n"
            )
        return (
            f"pair_style gran/ep pag_form {self.pag_form} {self.options}\n"
            f"pair_coeff 1 1 {self.model} {self.e_mod} {self.nu} {self.sigma_y}\n"
        )


def chain_state(chain: Chain) -> str:
    """Commands that create the chain, its material and the initial velocities."""
    d = 2.0 * chain.radius
    x_lo, x_hi = (-0.5, chain.n - 0.5) if chain.x_box is None else chain.x_box
    return (
        "units          si\n"
        "atom_style     sphere\n"
        "atom_modify    map array\n"
        "newton         off\n"
        "dimension      3\n"
        + ("boundary       s f f\n" if chain.x_box is None else "boundary       f f f\n")
        + "processors     * 1 1\n"
        "comm_modify    vel no\n"
        f"lattice        custom {d} a1 1 0 0 a2 0 1 0 a3 0 0 1 basis 0 0 0\n"
        f"region         box block {x_lo} {x_hi} -1 1 -1 1 units lattice\n"
        "create_box     1 box\n"
        f"region         line block -0.5 {chain.n - 0.5} -0.5 0.5 -0.5 0.5 units lattice\n"
        "create_atoms   1 region line\n"
        f"set            type 1 diameter {d}\n"
        f"set            type 1 density {chain.rho}\n"
        "group          first id 1\n"
        + ("" if chain.striker_rho is None else f"set atom 1 density {chain.striker_rho}\n")
        + chain.pair_commands()
        + f"velocity       all set {chain.drift} 0.0 0.0 units box\n"
        f"velocity       first set {chain.v0 + chain.drift} 0.0 0.0 units box\n"
    )


def chain_dynamics(
    chain: Chain,
    out: Path,
    tag: str,
    dump_every: int,
    thermo_every: int,
    check: str = "yes",
) -> str:
    """Commands not stored in a restart file: neighbors, time step, fixes, computes, output.

    Dumps go to ``out/contacts_<tag>.dump`` and ``out/atoms_<tag>.dump`` every ``dump_every``
    steps (none if 0) with 17 significant digits (enough to round-trip a double). The computes
    ``pid`` (atom IDs) and ``contact`` (p1..p5) are defined either way.
    """
    dumps = (
        f"dump           contacts all local {dump_every} {out}/contacts_{tag}.dump "
        "c_pid[1] c_pid[2] c_contact[1] c_contact[2] c_contact[3] c_contact[4] c_contact[5]\n"
        "dump_modify    contacts format float %.17g\n"
        f"dump           atoms all custom {dump_every} {out}/atoms_{tag}.dump "
        "id x y z vx vy vz\n"
        "dump_modify    atoms sort id format float %.17g\n"
    )
    return (
        f"neighbor       {0.1 * chain.radius} bin\n"
        f"neigh_modify   every 1 delay 0 check {check}\n"
        f"timestep       {chain.dt}\n"
        "fix            move all nve\n"
        "compute        ke all ke\n"
        "compute        pair all pair gran/ep\n"
        "variable       dissipated equal c_pair[1]\n"
        "thermo_style   custom step c_ke pe v_dissipated\n"
        "thermo_modify  format float %.17g\n"
        f"thermo         {thermo_every}\n"
        "compute        pid all property/local patom1 patom2 cutoff radius\n"
        "compute        contact all pair/local p1 p2 p3 p4 p5 cutoff radius\n"
        + (dumps if dump_every > 0 else "")
    )


def read_contacts(path: Path) -> dict[int, ContactRows]:
    """Per-contact dump -> {step: {(smaller ID, larger ID): [p1..p5]}} (through the package's
    ``dump local`` reader, :func:`granwave.core.dumps.read_local`)."""
    snapshots: dict[int, ContactRows] = {}
    for frame in read_local(path):
        first = frame.columns.index("c_pid[1]")
        rows: ContactRows = {}
        for values in frame.data:
            a, b = int(values[first]), int(values[first + 1])
            key = (min(a, b), max(a, b))
            if key in rows:
                raise AssertionError(f"contact {key} listed twice at step {frame.step}")
            rows[key] = values[first + 2 :].copy()
        snapshots[frame.step] = rows
    return snapshots


def read_atoms(path: Path) -> dict[int, FloatArray]:
    """Per-atom dump -> {step: array of rows [id, columns...] sorted by id} (through the
    package's per-atom reader, :func:`granwave.core.dumps.read_atoms`)."""
    return {frame.step: frame.data[np.argsort(frame.data[:, 0])] for frame in dump_atoms(path)}


def box_x(path: Path) -> dict[int, tuple[float, float]]:
    """x bounds of the box at each snapshot of a per-atom dump file."""
    return {
        frame.step: (float(frame.box[0, 0]), float(frame.box[0, 1]))
        for frame in dump_atoms(path)
    }


def relative_difference(a: FloatArray, b: FloatArray, scale: float | None = None) -> float:
    """Largest |a - b| divided by ``scale`` (default: the largest |a|, |b|)."""
    if scale is None:
        scale = float(max(np.max(np.abs(a)), np.max(np.abs(b))))
    if scale == 0.0:
        return float(np.max(np.abs(a - b)))
    return float(np.max(np.abs(a - b)) / scale)


def contact_difference(a: ContactRows, b: ContactRows, column: int) -> float:
    """Largest difference of one p-column over the contacts of two snapshots, relative to the
    largest magnitude of that column; the two must list the same contacts."""
    if set(a) != set(b):
        raise AssertionError(f"different contacts: {sorted(set(a) ^ set(b))}")
    keys = sorted(a)
    va = np.array([a[k][column] for k in keys])
    vb = np.array([b[k][column] for k in keys])
    return relative_difference(va, vb)


def read_restart_commands(restart: Path) -> str:
    """Commands that bring back a chain from a restart file.

    ``newton`` is given again because a restart file does not set it: LAMMPS keeps the input
    script's value (default ``on``), which pair gran/ep refuses. ``processors * 1 1`` splits the
    chain along its axis as ``inputs/chain.in`` does (it must precede ``read_restart``).
    """
    return f"newton off\nprocessors * 1 1\nread_restart {restart}\n"


def contacts_from_computes(lmp: Any) -> ContactRows:
    """Current per-contact values from the computes ``pid`` and ``contact`` of a live
    in-process LAMMPS (same layout as :func:`read_contacts`)."""
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY  # noqa: PLC0415

    ids = np.array(lmp.numpy.extract_compute("pid", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY), copy=True)
    values = np.array(
        lmp.numpy.extract_compute("contact", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY), copy=True
    )
    rows: ContactRows = {}
    for (a, b), v in zip(ids.astype(int), values, strict=True):
        rows[(min(a, b), max(a, b))] = v
    return rows


def yielded_then_separated(snapshots: dict[int, ContactRows], step: int) -> list[tuple[int, int]]:
    """Contacts that had yielded (residual overlap > 0) in some snapshot up to ``step`` and are
    no longer overlapping at ``step`` (absent from the ``cutoff radius`` listing)."""
    yielded: set[tuple[int, int]] = set()
    for s in sorted(snapshots):
        if s > step:
            break
        yielded |= {k for k, v in snapshots[s].items() if v[4] > 0.0}
    return sorted(yielded - set(snapshots[step]))

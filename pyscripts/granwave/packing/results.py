"""Results of one packing run and the files they are written to."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from granwave.core.contacts import ContactResults
from granwave.core.logs import energy_closure, striker_velocity
from granwave.core.tables import CONTACT_CSV, write_atoms, write_contacts
from granwave.core.wall import WallRecord
from granwave.packing.scene import PackingScene

FloatArray = NDArray[np.float64]

__all__ = ["CONTACT_CSV", "Loaded", "PackingResult"]


@dataclass(frozen=True)
class Loaded:
    """What ``inputs/packing.in`` loaded, as LAMMPS selected it (``load0.dump``, step 0).

    Attributes
    ----------
    ids : ndarray of int
        The loaded atoms: the bead of a ``bead`` load, row 0 for ``row``, the striker (not in
        the packing) for ``striker``; none for ``none``.
    x, y : ndarray
        Their centres at step 0 (m).
    row0 : ndarray of int
        The beads of row 0 (as the input groups them).
    row0_x, row0_y : ndarray
        Their centres (m).
    """

    ids: NDArray[np.int64]
    x: FloatArray
    y: FloatArray
    row0: NDArray[np.int64]
    row0_x: FloatArray
    row0_y: FloatArray

    @classmethod
    def from_columns(cls, ids: FloatArray, x: FloatArray, y: FloatArray,
                     loaded: FloatArray, in_row0: FloatArray) -> Loaded:
        """From the columns of ``load0.dump`` (``id x y v_isloaded v_isrow0``)."""
        on, row = np.asarray(loaded) != 0, np.asarray(in_row0) != 0
        ids = np.asarray(ids).astype(np.int64)
        return cls(ids[on], np.asarray(x)[on], np.asarray(y)[on], ids[row], np.asarray(x)[row],
                   np.asarray(y)[row])

    def summary(self) -> dict[str, Any]:
        """The loaded atoms' IDs and centres, for summary.json."""
        return {"ids": self.ids.tolist(), "x": self.x.tolist(), "y": self.y.tolist()}


@dataclass
class PackingResult:
    """Results of one packing run.

    Attributes
    ----------
    scene : PackingScene
        What was run.
    atoms : dict of str to ndarray
        The packing before the load (no striker): ``id``, ``x``, ``y``, ``z``, ``radius``,
        sorted by id (m).
    contacts : ContactResults
        Every contact that was ever listed (touching), found frame by frame.
    alpha_max : ndarray
        Largest overlap of each contact of ``contacts`` (m; as the pair style reports it).
    times : ndarray
        Sample times of the per-contact dump (s).
    thermo : dict of str to list of float
        Thermo columns: Time, c_ke, PotEng, v_dissipated, v_work, v_balance.
    lammps_version : int
        The LAMMPS that ran it.
    ranks : int
        MPI ranks of the run.
    wall_time : float
        Wall time of the LAMMPS run (s).
    loaded : Loaded
        What LAMMPS loaded, and row 0.
    wall : WallRecord, optional
        What the wall measured (a scene with a wall).
    sensors : (list of str, ndarray), optional
        A run with sensor beads: the columns of ``sensors.csv`` after ``time_s`` and their
        values at every sample of ``times`` (N), as the file holds them.
    """

    scene: PackingScene
    atoms: dict[str, FloatArray]
    contacts: ContactResults
    alpha_max: FloatArray
    times: FloatArray
    thermo: dict[str, list[float]]
    lammps_version: int
    ranks: int
    wall_time: float
    loaded: Loaded
    wall: WallRecord | None = None
    sensors: tuple[list[str], FloatArray] | None = None

    def carried_force(self) -> NDArray[np.bool_]:
        """Contacts whose force was ever above zero."""
        return self.contacts.carried_force()

    def energy_closure(self) -> float:
        """Largest |kinetic + pe + dissipated - work| over the run, relative to the final work
        (:func:`granwave.core.logs.energy_closure`)."""
        return energy_closure(self.thermo)

    def striker_rebound_velocity(self) -> float:
        """The striker's final velocity, signed along the load (+y; m/s;
        :func:`granwave.core.logs.striker_velocity`)."""
        return striker_velocity(self.thermo, self.scene.load)

    def summary(self) -> dict[str, Any]:
        """What summary.json holds."""
        import granwave  # noqa: PLC0415 (the version only)

        last = {k: float(v[-1]) for k, v in self.thermo.items()}
        return {
            "grains": int(self.atoms["id"].size),
            "contacts": int(self.carried_force().sum()),
            "dt": self.scene.dt,
            "steps": self.scene.steps,
            "work": last["v_work"],
            "kinetic": last["c_ke"],
            "potential": last["PotEng"],
            "dissipated": last["v_dissipated"],
            "energy_closure": self.energy_closure(),
            **({"striker_rebound_velocity_m_s": self.striker_rebound_velocity()}
               if self.scene.load == "striker" else {}),
            "loaded": self.loaded.summary(),
            **(self.wall.summary() if self.wall is not None else {}),
            "wall_time": self.wall_time,
            "ranks": self.ranks,
            "versions": {"granwave": granwave.__version__, "lammps": self.lammps_version},
            "scene": self.scene.to_dict(),
        }

    def write(self, directory: str | Path) -> list[Path]:
        """Write ``atoms.csv``, ``contacts.csv``, ``summary.json`` and, with a wall,
        ``wall.csv`` into ``directory``."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        atoms = write_atoms(out / "atoms.csv", self.atoms)
        contacts = write_contacts(out / "contacts.csv", self.contacts, self.alpha_max)
        summary = out / "summary.json"
        summary.write_text(json.dumps(self.summary(), indent=1))
        walls = [] if self.wall is None else [self.wall.write_csv(out / "wall.csv")]
        return [atoms, contacts, summary, *walls]

"""A flat wall closing a scene (``fix wall/gran_ep``, docs/fix_wall_gran_ep.md): what it is
made of, the ``-var`` settings that place it, and what a run measured at it.

A chain's wall stands across x just touching its last bead, a packing's along x just touching
its top row (``inputs/chain.in``, ``inputs/packing.in``). The wall is rigid (no compliance) or
of a :class:`~granwave.core.material.Material`; the bead–wall contact is the beads' law with
R* the bead's radius and E* from the bead and the wall.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from granwave.core.law import ContactLaw, effective_modulus
from granwave.core.material import MATERIALS, Material
from granwave.core.sensors import write_sensors

RIGID = "rigid"
# what a scene's ``wall`` holds: no wall, a rigid one, or one of a material
Wall = str | Material | None

# the file inputs/*.in write the wall force to at the per-contact samples (fix ave/time)
SAMPLES = "wall.dat"
# thermo columns of the wall's global vector (fix wall/gran_ep): force, impulse transmitted,
# energy dissipated, elastic energy stored
FORCE, IMPULSE, DISSIPATED, STORED = (f"f_wall[{i}]" for i in range(1, 5))


def check_wall(wall: Wall) -> None:
    """A scene's wall: None, ``"rigid"`` or a Material.

    Raises
    ------
    ValueError
        For anything else.
    """
    if wall is None or wall == RIGID or isinstance(wall, Material):
        return
    raise ValueError(f"wall must be None, {RIGID!r} or a Material, got {wall!r}")


def wall_law(bead: Material, wall: Wall, model: str, pag_form: str = "printed",
             thornton_pressure: str = "p_y") -> ContactLaw:
    """The law of a bead's contact with ``wall``, as ``fix wall/gran_ep`` takes it from
    gran/ep: E* from bead and wall (rigid: no compliance) and the smaller sigma_y (rigid: the
    bead's); R* is the bead's radius.

    Raises
    ------
    ValueError
        For no wall (None).
    """
    check_wall(wall)
    if wall is None:
        raise ValueError("no wall, so no wall contact law")
    if isinstance(wall, Material):
        return bead.law(model, pag_form, other=wall, thornton_pressure=thornton_pressure)
    return ContactLaw(model, sigma_y=bead.sigma_y, pag_form=pag_form,
                      thornton_pressure=thornton_pressure,
                      estar=effective_modulus(bead.E, bead.nu, math.inf, 0.0))


def parse_wall(name: str) -> Wall:
    """The wall a command line names: ``none``, ``rigid`` or a material of
    :data:`~granwave.core.material.MATERIALS`.

    Raises
    ------
    ValueError
        For another name (the message lists the allowed ones).
    """
    if name == "none":
        return None
    if name == RIGID:
        return RIGID
    if name in MATERIALS:
        return MATERIALS[name]
    raise ValueError(f"unknown wall {name!r}: expected none, rigid or a material "
                     f"({', '.join(MATERIALS)})")


def wall_to_data(wall: Wall) -> str | dict[str, float] | None:
    """The wall as plain data (for a scene's ``to_dict``)."""
    return asdict(wall) if isinstance(wall, Material) else wall


def wall_from_data(data: str | dict[str, float] | None) -> Wall:
    """Inverse of :func:`wall_to_data`."""
    return Material(**data) if isinstance(data, dict) else data


def wall_variables(wall: Wall) -> dict[str, str]:
    """The ``-var`` settings of ``inputs/chain.in`` and ``inputs/packing.in`` for the wall
    (none for no wall, so that such a run's settings are what they always were)."""
    if wall is None:
        return {}
    if wall == RIGID:
        return {"wall": RIGID}
    assert isinstance(wall, Material)
    return {"wall": "material", "E_w": repr(wall.E), "nu_w": repr(wall.nu),
            "sigma_y_w": repr(wall.sigma_y)}


def wall_energy(thermo: dict[str, list[float]]) -> NDArray[np.float64]:
    """The energy a wall's contacts store and dissipated by each thermo line (J; zeros without
    a wall): the wall's part of the energy balance ``v_balance``."""
    if IMPULSE not in thermo:
        return np.zeros(len(thermo["Time"]))
    return np.asarray(thermo[STORED], dtype=float) + np.asarray(thermo[DISSIPATED], dtype=float)


@dataclass(frozen=True)
class WallRecord:
    """What a run measured at its wall.

    Attributes
    ----------
    times : ndarray
        Sample times (s): those of the per-contact samples.
    force : ndarray
        Normal force on the wall at each sample (N; > 0 when beads press it).
    impulse : float
        Impulse transmitted to the wall over the run (N s), the time integral of the force at
        every step (not only at the samples).
    dissipated : float
        Energy dissipated in the bead–wall contacts over the run (J).
    """

    times: NDArray[np.float64]
    force: NDArray[np.float64]
    impulse: float
    dissipated: float

    @classmethod
    def from_run(cls, work: Path, thermo: dict[str, list[float]],
                 times: NDArray[np.float64]) -> WallRecord:
        """Read a run's wall samples (``wall.dat`` in ``work``) and its thermo columns; the
        samples are those of the per-contact dump, at its ``times`` (one definition of the
        sample times: LAMMPS' accumulated ``time`` differs from them in the last digits); a
        step written twice (a resumed run's restart step) counts once.

        Raises
        ------
        RuntimeError
            If the file holds another number of samples.
        """
        samples = np.loadtxt(work / SAMPLES, comments="#", ndmin=2)
        # (a resumed run writes the sample of its restart step again)
        samples = samples[np.concatenate([[True], np.diff(samples[:, 0]) > 0])]
        if len(samples) != len(times):
            raise RuntimeError(f"{len(samples)} wall samples in {work / SAMPLES} for "
                               f"{len(times)} per-contact samples")
        return cls(np.asarray(times, dtype=np.float64), samples[:, 2].copy(),
                   float(thermo[IMPULSE][-1]), float(thermo[DISSIPATED][-1]))

    def summary(self) -> dict[str, float]:
        """The wall's entries of summary.json: the peak force over the samples (as a contact's
        peak is), the impulse and the dissipated energy."""
        return {"wall_peak_force_N": float(self.force.max()),
                "wall_impulse_Ns": self.impulse,
                "wall_dissipated_J": self.dissipated}

    def write_csv(self, path: Path) -> Path:
        """``wall.csv``: ``time_s,force_N`` at every sample (the time-series writer of
        ``sensors.csv``)."""
        return write_sensors(path, self.times, ["force_N"], self.force[:, None])

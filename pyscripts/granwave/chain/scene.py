"""The chain scene: everything that defines one chain run, validated before any LAMMPS work."""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from granwave.core.adaptive import AdaptiveStep, adaptive_step
from granwave.core.alerts import CoarsePulseWarning
from granwave.core.beads import Bead, distinct
from granwave.core.law import MIN_PULSE_STEPS, ContactLaw, check_names
from granwave.core.material import DEFAULT_RADIUS, Material
from granwave.core.scene import SceneData
from granwave.core.timestep import ImpactLoad, contacts_reached, resolve_timestep
from granwave.core.wall import Wall, wall_variables

PROFILES = ("uniform", "alternating", "tapered")
# what hits bead 1: the half-sine pulse, or a striker bead (atom N+1)
LOADS = ("pulse", "striker")
# the scene's fields of a striker, left out of a pulse scene's plain data (as they were before)
STRIKER_FIELDS = ("load", "v", "striker_radius", "striker_material")
# the fields a list of beads replaces (they are then bead 1's, and the count)
BEADS_FIELDS = ("n_beads", "radius", "material")

# relative mismatch tolerated between a given impulse and 2 P T / pi
_LOAD_RTOL = 1e-9


@dataclass(frozen=True)
class ChainScene(SceneData):
    """A 1-D chain of beads hit on bead 1 by a half-sine force or a striker (``inputs/chain.in``).

    Give the pulse either as the amplitude ``P`` or as the impulse ``impulse`` = 2 P T / pi,
    with the duration ``T``; both may be given only if they agree. A striker (``load =
    "striker"``) takes its speed ``v`` instead, and no pulse: ``P`` is then set to None and
    ``T`` is not used.

    Parameters
    ----------
    n_beads : int
        Beads in the chain, at least 2.
    radius : float
        Radius of bead 1 (m).
    profile : {"uniform", "alternating", "tapered"}
        Radii along the chain: all equal; odd beads ``radius`` and even beads ``radius2``;
        or ``radius * taper**(i-1)``.
    radius2 : float, optional
        Radius of the even beads for ``alternating`` (defaults to ``radius``).
    taper : float
        Ratio of successive radii for ``tapered`` (> 0, not 1).
    material : Material
        Bead material.
    model, pag_form : str
        Contact model and PAG form, as in ``pair_style gran/ep``.
    P, T, impulse : float
        Pulse amplitude (N), duration (s) and impulse (N s).
    dt : float, optional
        Time step (s). Default: the paper's 5 ns, or, with ``target_error``, the step
        :func:`granwave.core.timestep.suggest_timestep` picks for it (both only if they agree).
    t_end : float
        Simulated time (s).
    target_error : float, optional
        Largest relative peak-force error wanted (e.g. 1e-3); the time step follows from it.
        Giving a ``dt`` that differs from the suggested one is a contradiction and an error.
    sample_every : int
        Steps between per-contact samples (dump local); 0 for none.
    thermo_every : int
        Steps between energy samples.
    adaptive : bool
        Adapt the time step during the run (``fix dt/gran_ep``, docs/fix_dt_gran_ep.md): every
        10 steps dt is set from the stiffest touching contact and the pulse, for
        ``target_error`` (default 1e-3); ``dt`` (or the fixed rule's step) is the first step,
        the run lasts until ``t_end`` and :attr:`steps` is only the estimate ``t_end / dt``.
        Sample and thermo intervals stay in steps.
    load : {"pulse", "striker"}
        The half-sine pulse on bead 1, or a striker: one more bead (atom N+1), just touching
        bead 1 (with the neighbours' gap), moving at ``v`` along +x.
    v : float, optional
        Striker speed (m/s), for ``striker``.
    striker_radius : float, optional
        Striker radius (m); default: ``radius`` (bead 1's).
    striker_material : Material, optional
        Striker material; default: ``material``. Another material is a second atom type, whose
        contact with bead 1 gran/ep mixes (E* from both, the smaller sigma_y).
    wall : None, "rigid" or Material
        A flat wall across x just touching bead N (``fix wall/gran_ep``,
        docs/fix_wall_gran_ep.md), rigid or of a material; None: the chain's end is free.
    beads : tuple of Bead, optional
        Beads of more than one kind: one ``(radius, Material)`` per bead, bead 1 (the loaded
        end) first, e.g. :func:`granwave.core.beads.read_beads` of a beads file. It replaces
        ``n_beads``, ``radius`` and ``material`` (which become its count and bead 1's; given
        otherwise they are a contradiction) and the profile (which must stay ``uniform``).
        Each material is an atom type of its own (the striker's too, if it is another);
        unlike neighbours are mixed by gran/ep's rule.
    """

    n_beads: int = 100
    radius: float = DEFAULT_RADIUS
    profile: str = "uniform"
    radius2: float | None = None
    taper: float = 0.95
    material: Material = field(default_factory=Material)
    model: str = "pag"
    pag_form: str = "printed"
    P: float | None = 20e3
    T: float = 10e-6
    impulse: float | None = None
    dt: float | None = None
    t_end: float = 200e-6
    sample_every: int = 20
    thermo_every: int = 1000
    target_error: float | None = None
    adaptive: bool = False
    load: str = "pulse"
    v: float | None = None
    striker_radius: float | None = None
    striker_material: Material | None = None
    wall: Wall = None
    beads: tuple[Bead, ...] | None = None

    def __post_init__(self) -> None:
        self._resolve_beads()
        self._check_load()
        self._check_wall()
        if not isinstance(self.n_beads, int) or self.n_beads < 2:
            raise ValueError(f"n_beads must be an integer >= 2, got {self.n_beads!r}")
        if not self.radius > 0:
            raise ValueError(f"radius must be > 0, got {self.radius}")
        if self.profile not in PROFILES:
            raise ValueError(f"unknown profile {self.profile!r}: expected one of {PROFILES}")
        if self.radius2 is not None and not self.radius2 > 0:
            raise ValueError(f"radius2 must be > 0, got {self.radius2}")
        if self.profile == "tapered" and not (self.taper > 0 and self.taper != 1.0):
            raise ValueError(f"taper must be > 0 and not 1 for a tapered chain, got {self.taper}")
        check_names(self.model, self.pag_form)
        if not self.striker:
            self._check_pulse()
        object.__setattr__(self, "dt", resolve_timestep(self.dt, self.target_error,
                                                        self.impact_load, self.t_end))
        if not self.striker and self.target_error is None and self.T / self.dt < MIN_PULSE_STEPS:
            # (at a step the rule chose for target_error the pulse's shape is accounted for)
            warnings.warn(
                f"the time step dt = {self.dt} s resolves the pulse T = {self.T} s with only "
                f"{self.T / self.dt:.3g} steps (fewer than {MIN_PULSE_STEPS:.0f}): its impulse "
                "is applied exactly, but its shape coarsely; for a chosen peak-force accuracy "
                "give target_error instead of dt (docs/accuracy.md)",
                CoarsePulseWarning,
                stacklevel=3,
            )
        if not isinstance(self.adaptive, bool):
            raise ValueError(f"adaptive must be True or False, got {self.adaptive!r}")
        for name in ("sample_every", "thermo_every"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < (0 if name == "sample_every" else 1):
                raise ValueError(f"{name} must be an integer >= "
                                 f"{0 if name == 'sample_every' else 1}, got {value!r}")

    def _resolve_beads(self) -> None:
        """Check ``beads`` and take ``n_beads``, ``radius`` and ``material`` from it."""
        if self.beads is None:
            return
        beads = []
        for k, bead in enumerate(self.beads, start=1):
            try:
                r, m = bead
            except (TypeError, ValueError):
                raise ValueError(f"bead {k}: expected (radius, Material), got {bead!r}") from None
            if isinstance(r, bool) or not isinstance(r, int | float) or not 0 < r < math.inf:
                raise ValueError(f"bead {k}: radius must be > 0 (m), got {r!r}")
            if not isinstance(m, Material):
                raise ValueError(f"bead {k}: material must be a Material, got {m!r}")
            beads.append(Bead(float(r), m))
        if len(beads) < 2:
            raise ValueError(f"beads must hold at least 2 beads, got {len(beads)}")
        if self.profile != "uniform" or self.radius2 is not None:
            raise ValueError(f"beads gives every radius: it takes no profile "
                             f"({self.profile!r}) or radius2 ({self.radius2!r})")
        derived = {"n_beads": len(beads), "radius": beads[0].radius,
                   "material": beads[0].material}
        defaults = {f.name: (f.default_factory() if f.default is dataclasses.MISSING
                             else f.default)  # type: ignore[misc]
                    for f in dataclasses.fields(self) if f.name in BEADS_FIELDS}
        for name, value in derived.items():
            given = getattr(self, name)
            if given != defaults[name] and given != value:
                raise ValueError(f"{name} = {given!r} contradicts beads, which gives "
                                 f"{name} = {value!r}; give beads alone")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "beads", tuple(beads))

    def bead_materials(self) -> list[Material]:
        """Material of every bead, bead 1 first."""
        if self.beads is not None:
            return [b.material for b in self.beads]
        return [self.material] * self.n_beads

    def contact_laws(self) -> ContactLaw | list[ContactLaw]:
        """The law of the beads, or with beads of more than one kind that of each contact
        (bead k with bead k + 1, gran/ep's mixing rule)."""
        m = self.bead_materials()
        if all(x == self.material for x in m):
            return self.law()
        return [a.law(self.model, self.pag_form, other=b) for a, b in zip(m[:-1], m[1:],
                                                                          strict=True)]

    def atom_types(self) -> list[Material]:
        """The materials of LAMMPS' atom types (type k + 1 is entry k) of a scene with
        ``beads``: the beads' distinct materials, then the striker's if it is another."""
        mats = self.bead_materials() + ([self.striker_mat] if self.striker else [])
        return distinct(mats)

    def _check_pulse(self) -> None:
        """The pulse's checks: T, and P or the impulse (agreeing if both are given)."""
        if not self.T > 0:
            raise ValueError(f"pulse duration T must be > 0, got {self.T}")
        if self.P is None and self.impulse is None:
            raise ValueError("give the load as P (amplitude) or impulse, with T")
        if self.P is not None and not self.P > 0:
            raise ValueError(f"pulse amplitude P must be > 0, got {self.P}")
        if self.impulse is not None and not self.impulse > 0:
            raise ValueError(f"impulse must be > 0, got {self.impulse}")
        if self.P is not None and self.impulse is not None:
            implied = 2.0 * self.P * self.T / math.pi
            if abs(implied - self.impulse) > _LOAD_RTOL * self.impulse:
                raise ValueError(
                    f"contradictory load: P = {self.P} N and T = {self.T} s give an impulse of "
                    f"{implied} N s, not impulse = {self.impulse} N s; give P or impulse"
                )

    def _check_load(self) -> None:
        """The load's own checks, before any other (a striker clears the pulse's P)."""
        if self.load not in LOADS:
            raise ValueError(f"unknown load {self.load!r}: expected one of {LOADS}")
        if not self.striker:
            given = [f"{name} = {getattr(self, name)!r}" for name in STRIKER_FIELDS[1:]
                     if getattr(self, name) is not None]
            if given:
                raise ValueError(f"a pulse load takes no striker, got {', '.join(given)}")
            return
        if self.v is None or not 0 < self.v < math.inf:
            raise ValueError(f"a striker needs a speed v > 0 (m/s), got v = {self.v}")
        self._check_striker_body()
        if self.impulse is not None:
            raise ValueError(f"a striker load takes v, not an impulse ({self.impulse} N s)")
        object.__setattr__(self, "P", None)

    @property
    def striker(self) -> bool:
        """Whether bead 1 is hit by a striker (else by the pulse)."""
        return self.load == "striker"

    @property
    def striker_r(self) -> float:
        """The striker's radius (m): ``striker_radius``, or bead 1's."""
        return self.radius if self.striker_radius is None else float(self.striker_radius)

    @property
    def amplitude(self) -> float:
        """Pulse amplitude P (N), from P or from the impulse."""
        if self.P is not None:
            return float(self.P)
        assert self.impulse is not None
        return float(self.impulse) * math.pi / (2.0 * self.T)

    @property
    def total_impulse(self) -> float:
        """Impulse of the pulse, 2 P T / pi (N s)."""
        return 2.0 * self.amplitude * self.T / math.pi

    @property
    def steps(self) -> int:
        """Number of time steps of the run (with ``adaptive``, the estimate at the first dt)."""
        return round(self.t_end / self.dt)

    def adaptive_settings(self) -> AdaptiveStep:
        """Settings of ``fix dt/gran_ep`` for this scene's target (used when ``adaptive``)."""
        assert self.dt is not None
        return adaptive_step(self.impact_load(), self.target_error, self.dt)

    def radii(self) -> list[float]:
        """Radius of every bead, bead 1 first (m)."""
        if self.beads is not None:
            return [b.radius for b in self.beads]
        r2 = self.radius if self.radius2 is None else self.radius2
        if self.profile == "uniform":
            return [self.radius] * self.n_beads
        if self.profile == "alternating":
            return [self.radius if i % 2 == 0 else r2 for i in range(self.n_beads)]
        return [self.radius * self.taper**i for i in range(self.n_beads)]

    def impact_load(self) -> ImpactLoad:
        """What the time-step rule needs: the law, the contacts along the chain, the pulse, and
        how many contacts the front can cross by t_end (:func:`contacts_reached`)."""
        r = np.asarray(self.radii(), dtype=float)
        pairs = np.column_stack([r[:-1], r[1:]])
        m = self.bead_materials()
        materials = list(zip(m[:-1], m[1:], strict=True))
        if self.striker:
            # the rule's striker form, row 0 (striker, bead 1), each with its own material
            assert self.v is not None
            rows = [(self.striker_mat, m[0]), *materials]
            load = ImpactLoad(self.law(), self.material,
                              np.vstack([[self.striker_r, r[0]], pairs]), 0.0, 0.0,
                              speed=self.v, materials=self._kinds(rows))
            reach = contacts_reached(load, self.t_end, self.n_beads)
            return dataclasses.replace(load, contacts=reach)
        load = ImpactLoad(self.law(), self.material, pairs, self.amplitude, self.T,
                          materials=self._kinds(materials))
        reach = contacts_reached(load, self.t_end, self.n_beads - 1)
        return dataclasses.replace(load, contacts=reach)

    def _kinds(self, rows: list[tuple[Material, Material]]
               ) -> tuple[tuple[Material, Material], ...] | None:
        """``rows`` as :attr:`ImpactLoad.materials`; None if every body is of ``material``
        (the one-material rule, unchanged)."""
        if all(a == self.material and b == self.material for a, b in rows):
            return None
        return tuple(rows)

    def variables(self, out: str) -> dict[str, str]:
        """The ``-var`` settings of ``inputs/chain.in`` for this scene, writing into ``out``."""
        m = self.material
        values: dict[str, Any] = {
            "N": self.n_beads, "R": self.radius, "profile": self.profile,
            "R2": self.radius if self.radius2 is None else self.radius2, "q": self.taper,
            "rho": m.rho, "E": m.E, "nu": m.nu, "sigma_y": m.sigma_y,
            "model": self.model, "pag_form": self.pag_form,
            "P": None if self.striker else self.amplitude, "T": self.T, "dt": self.dt,
            "t_end": self.t_end,
            "thermo_every": self.thermo_every, "dump_every": self.sample_every, "out": out,
        }
        if self.striker:
            s = self.striker_mat
            del values["P"]
            values.update({"load": "striker", "v": self.v, "Rs": self.striker_r,
                           "rho_s": s.rho, "E_s": s.E, "nu_s": s.nu, "sigma_y_s": s.sigma_y})
        if self.beads is not None:
            # the beads, their types and Pair Coeffs: granwave.chain.data.write_chain_data writes it
            values.update({"profile": "data", "beads": f"{out}/chain.data"})
            if self.striker:
                values["stype"] = self.atom_types().index(self.striker_mat) + 1
        settings = {k: repr(v) if isinstance(v, float) else str(v) for k, v in values.items()}
        settings.update(wall_variables(self.wall))
        if self.adaptive:
            settings.update(self.adaptive_settings().variables())
        return settings

    def key_data(self) -> dict[str, Any]:
        """The physical run, as plain data: equal for two scenes that run the same chain.

        The load is its amplitude (to 12 digits, so that ``P`` and the ``impulse`` it implies
        agree), the time step the resolved ``dt`` (not the ``target_error`` it came from), and
        ``radius2`` or ``taper`` only for the profile that uses it. ``adaptive`` is kept
        only when True (with the target its fractions come from), so the keys of fixed-step
        runs are those they always had.
        """
        data = self.to_dict()
        if not self.striker:
            data["P"] = float(f"{self.amplitude:.12g}")
        if self.adaptive:
            data["adaptive"] = self.adaptive_settings().variables()
        for unused in ("impulse", "target_error"):
            data.pop(unused)
        if self.profile == "alternating":
            data["radius2"] = self.radius if self.radius2 is None else self.radius2
        else:
            data.pop("radius2")
        if self.profile != "tapered":
            data.pop("taper")
        return data

    def to_dict(self) -> dict[str, Any]:
        """All parameters, as plain data; a pulse scene's without the striker's fields (what it
        stored before strikers existed)."""
        data = super().to_dict()
        if not self.striker:
            for name in STRIKER_FIELDS:
                del data[name]
        if self.beads is None:
            del data["beads"]
        else:
            data["beads"] = [{"radius": b.radius, "material": dataclasses.asdict(b.material)}
                             for b in self.beads]
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ChainScene:
        """Inverse of :meth:`to_dict` (validated again)."""
        data = dict(data)
        if data.get("beads") is not None:
            data["beads"] = tuple(Bead(float(b["radius"]), Material(**b["material"]))
                                  for b in data["beads"])
        return super().from_dict(data)

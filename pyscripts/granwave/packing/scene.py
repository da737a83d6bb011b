"""The packing scene: a planar packing of spheres and its load, validated before any LAMMPS work."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from granwave.core.adaptive import adaptive_step
from granwave.core.beads import check_ids, distinct
from granwave.core.law import check_names
from granwave.core.material import DEFAULT_RADIUS, Material
from granwave.core.scene import SceneData
from granwave.core.timestep import ImpactLoad, resolve_timestep
from granwave.core.wall import Wall, wall_variables
from granwave.packing.stored import check_packing_file, load_variables, read_packing

LATTICES = ("hex", "square", "random")
# how a random packing is made: compressed to jamming (granwave.packing.prepare), deposited
# under gravity (granwave.packing.deposit) or jammed under a falling pressure
# (granwave.packing.jam)
PREPARATIONS = ("compress", "deposit", "jam")
LOADS = ("row", "bead", "striker")
# a striker's own radius and material, left out of a scene's plain data when not given (what it
# stored before they existed)
STRIKER_FIELDS = ("striker_radius", "striker_material")

# the default pulse (the paper's, Sect. 3.2, as for chains)
DEFAULT_P = 20e3
DEFAULT_T = 10e-6


def deposit_min_width(rmax: float, periodic: bool) -> float:
    """The width a deposit's box must exceed, for spheres of largest radius ``rmax``: a sphere
    rolling on another reaches spheres up to 4 rmax from its support's centre, so between walls
    it must fit beside the largest, and periodic it must meet one image of each other. A
    jammed packing's box is held to it too (it needs less: a sphere between the walls, one
    image of each other periodic)."""
    return (8.0 if periodic else 4.0) * rmax


def check_deposit_width(width: float, rmax: float, periodic: bool) -> None:
    """Refuse a box no wider than :func:`deposit_min_width` (ValueError naming both)."""
    reach = deposit_min_width(rmax, periodic)
    if not width > reach:
        raise ValueError(f"width {width} must exceed {'eight' if periodic else 'four'} of the "
                         f"largest radii ({reach}){' when periodic' if periodic else ''}")


@dataclass(frozen=True)
class PackingScene(SceneData):
    """Spheres whose centres lie in one plane, hit by a pulse or a striker (``inputs/packing.in``).

    Parameters
    ----------
    lattice : {"hex", "square", "random"}, optional
        Just-touching lattices with rows along x (row 0 at the smallest y), or a disordered,
        polydisperse packing prepared inside LAMMPS from ``seed``. Default ``hex``, or what
        ``packing`` holds.
    across, rows : int, optional
        Beads per row and rows (for ``random``: ``across * rows`` grains in a box ``across``
        mean diameters wide, :mod:`granwave.packing.prepare`). Default 9 and 9, or what
        ``packing`` holds.
    periodic_across : bool
        Periodic along x (a lattice then needs ``across >= 3``).
    polydispersity : float
        ``random`` only: radii uniform in ``radius (1 +- polydispersity)``, in [0, 1).
    seed : int
        ``random`` only: the seed of the preparation (same seed, same packing), >= 1.
    preparation : {"compress", "deposit", "jam"}
        ``random`` only: how the packing is made. ``compress``: inserted at random, compressed
        quasi-statically until jammed, then released (:mod:`granwave.packing.prepare`; cost
        about N^1.5, a minute at 6400 grains). ``deposit``: dropped one by one onto a floor,
        each rolling until it rests on two others (:mod:`granwave.packing.deposit`; O(N), a
        few seconds at 1e5 grains), stable under gravity only. ``jam``: started at random,
        jammed under a lid whose pressure falls stage by stage towards the jamming point,
        then expanded until nothing overlaps (:mod:`granwave.packing.jam`; as well jammed as
        ``compress``, about 4 minutes at 1e5 grains). All store a packing at rest, touching
        without stress.
    packing : str, optional
        A stored packing (a LAMMPS data file, e.g. the ``packing.data`` of an earlier run) to
        reuse instead of building one. ``lattice``, ``across`` and ``rows`` then come from it
        (:meth:`~granwave.packing.stored.StoredPacking.layout`); any of them given must agree
        with it (for ``random``, ``across * rows`` must be its number of grains; for a
        lattice, ``radius`` must be its beads' radius).
    load : {"row", "bead", "striker"}
        The half-sine force on every bead of row 0 (along +y) or on its middle bead (along
        ``direction``), or a striker bead moving at ``v`` along +y.
    P, T : float, optional
        Pulse amplitude (N) and duration (s), for ``row`` and ``bead`` (default 20 kN and
        10 us, the paper's pulse); a striker takes none.
    v : float, optional
        Striker speed (m/s), for ``striker``.
    striker_radius : float, optional
        Striker radius (m), for ``striker``; default: the beads' largest (``radius`` for a
        lattice, the largest of a random or stored packing).
    striker_material : Material, optional
        Striker material, for ``striker``; default: ``material``. Another material is an atom
        type of its own, whose contacts with the beads gran/ep mixes (E* from both, the smaller
        sigma_y).
    direction : float
        ``bead`` only: direction of the force, degrees from +x (90: +y).
    radius : float
        Bead radius (m; the mean radius for ``random``).
    material : Material
        Bead material.
    model, pag_form : str
        Contact model and PAG form, as in ``pair_style gran/ep``.
    dt : float, optional
        Time step (s); default 5 ns, or the step ``target_error`` asks for.
    target_error : float, optional
        Largest relative peak-force error wanted; the time step follows from the chain rule
        (:func:`granwave.core.timestep.suggest_timestep`) applied to the loaded bead (or the
        striker) and a neighbour, with the load's energy shared among the contacts it meets
        (:meth:`impact_load`). Measured on held-out packings in docs/accuracy.md ("The rule on
        packings (held-out)").
    t_end : float
        Simulated time (s).
    sample_every : int
        Steps between per-contact samples (dump local); at least 1.
    atoms_every : int
        Steps between per-atom dumps (0: none).
    thermo_every : int
        Steps between energy samples.
    adaptive : bool
        Adapt the time step during the run (``fix dt/gran_ep``, docs/fix_dt_gran_ep.md), as
        :class:`granwave.chain.ChainScene` does: ``dt`` is the first step, the run lasts until
        ``t_end``, :attr:`steps` is the estimate ``t_end / dt``; needs ``atoms_every = 0``.
    wall : None, "rigid" or Material
        A flat wall along x just touching the top row (``fix wall/gran_ep``,
        docs/fix_wall_gran_ep.md), rigid or of a material; None: the top is free.
    materials : tuple of (int, Material), optional
        Beads of more than one kind: the material of each atom ID named (IDs as in
        ``atoms.csv``, 1..grains, each once), e.g. the items of
        :func:`granwave.core.beads.read_materials` of a materials file; the other beads keep
        ``material``. Each other material is an atom type of its own (:meth:`atom_types`),
        mixed with its neighbours by gran/ep's rule.
    """

    lattice: str | None = None
    across: int | None = None
    rows: int | None = None
    periodic_across: bool = False
    polydispersity: float = 0.0
    seed: int = 1
    preparation: str = "compress"
    packing: str | None = None
    load: str = "bead"
    P: float | None = None
    T: float | None = None
    v: float | None = None
    direction: float = 90.0
    radius: float = DEFAULT_RADIUS
    material: Material = field(default_factory=Material)
    model: str = "pag"
    pag_form: str = "printed"
    dt: float | None = None
    target_error: float | None = None
    t_end: float = 100e-6
    sample_every: int = 20
    atoms_every: int = 0
    thermo_every: int = 1000
    adaptive: bool = False
    striker_radius: float | None = None
    striker_material: Material | None = None
    wall: Wall = None
    materials: tuple[tuple[int, Material], ...] | None = None

    def __post_init__(self) -> None:
        if self.lattice is not None and self.lattice not in LATTICES:
            raise ValueError(f"unknown lattice {self.lattice!r}: expected one of {LATTICES}")
        for name in ("across", "rows"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                      or value < 1):
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not self.radius > 0:
            raise ValueError(f"radius must be > 0, got {self.radius}")
        self._resolve_layout()
        assert self.lattice is not None and self.across is not None and self.rows is not None
        if self.periodic_across and self.lattice != "random" and self.across < 3:
            raise ValueError(
                f"a periodic row needs across >= 3 beads, got {self.across}: contacts are "
                "keyed by atom ID, so a bead must not touch two images of one neighbour")
        if not 0.0 <= self.polydispersity < 1.0:
            raise ValueError(f"polydispersity must be in [0, 1), got {self.polydispersity}")
        if self.polydispersity > 0 and self.lattice != "random":
            raise ValueError(f"polydispersity {self.polydispersity} needs lattice 'random'; "
                             f"the {self.lattice} lattice has equal beads")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 1:
            raise ValueError(f"seed must be an integer >= 1, got {self.seed!r}")
        if self.preparation not in PREPARATIONS:
            raise ValueError(f"unknown preparation {self.preparation!r}: expected one of "
                             f"{PREPARATIONS}")
        if self.preparation != "compress" and (self.lattice != "random" or self.packing):
            raise ValueError(f"preparation {self.preparation!r} makes a random packing: it "
                             f"needs lattice 'random' and no stored packing, got lattice "
                             f"{self.lattice!r}" + (f" and packing {self.packing!r}"
                                                     if self.packing else ""))
        if self.lattice == "random":
            self._check_random()
        reach = deposit_min_width(1.0 + self.polydispersity, self.periodic_across) / 2.0
        if self.preparation in ("deposit", "jam") and not self.across > reach:
            raise ValueError(
                f"a {'periodic ' if self.periodic_across else ''}"
                f"{'deposit' if self.preparation == 'deposit' else 'jammed packing'} is across = "
                f"{self.across} mean diameters wide, which must exceed "
                f"{'four' if self.periodic_across else 'two'} of the largest diameters, "
                f"{reach / (1.0 + self.polydispersity):g} (1 + polydispersity) = {reach:g}")
        if self.load not in LOADS:
            raise ValueError(f"unknown load {self.load!r}: expected one of {LOADS}")
        if self.load == "striker":
            if self.v is None or not self.v > 0 or not math.isfinite(self.v):
                raise ValueError(f"a striker needs a speed v > 0 (m/s), got {self.v}")
            if self.P is not None or self.T is not None:
                raise ValueError(f"a striker load takes v, not P ({self.P}) and T ({self.T})")
            self._check_striker()
        else:
            given = [f"{name} = {getattr(self, name)!r}" for name in STRIKER_FIELDS
                     if getattr(self, name) is not None]
            if given:
                raise ValueError(f"a {self.load} load takes no striker, got {', '.join(given)}")
            for name, default in (("P", DEFAULT_P), ("T", DEFAULT_T)):
                if getattr(self, name) is None:
                    object.__setattr__(self, name, default)
            if self.v is not None:
                raise ValueError(f"a {self.load} load takes P and T, not v = {self.v}")
            if self.P is None or not self.P > 0 or not math.isfinite(self.P):
                raise ValueError(f"pulse amplitude P must be > 0 (N), got {self.P}")
            if self.T is None or not self.T > 0 or not math.isfinite(self.T):
                raise ValueError(f"pulse duration T must be > 0 (s), got {self.T}")
        if not math.isfinite(self.direction):
            raise ValueError(f"direction must be finite, got {self.direction}")
        if self.load == "row" and math.fmod(self.direction, 360.0) % 360.0 != 90.0:
            raise ValueError(f"a row load pushes along +y (direction 90), got direction "
                             f"{self.direction}; give one bead (load 'bead') another direction")
        check_names(self.model, self.pag_form)
        self._check_wall()
        self._check_materials()
        object.__setattr__(self, "dt", resolve_timestep(self.dt, self.target_error,
                                                        self.impact_load, self.t_end))
        if not isinstance(self.adaptive, bool):
            raise ValueError(f"adaptive must be True or False, got {self.adaptive!r}")
        if self.adaptive and self.atoms_every > 0:
            raise ValueError(f"atoms_every = {self.atoms_every} with adaptive: the per-atom "
                             "analyses take times from the step, which an adaptive step does "
                             "not allow; use atoms_every = 0 (the per-contact dump has its times)")
        for name, low in (("sample_every", 1), ("atoms_every", 0), ("thermo_every", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")

    def _check_materials(self) -> None:
        """``materials``: (ID, Material) pairs, each ID once and a bead of the packing."""
        if self.materials is None:
            return
        pairs = []
        for item in self.materials:
            try:
                i, m = item
            except (TypeError, ValueError):
                raise ValueError(f"materials: expected (atom ID, Material) pairs, got "
                                 f"{item!r}") from None
            if isinstance(i, bool) or not isinstance(i, int) or not isinstance(m, Material):
                raise ValueError(f"materials: expected (atom ID, Material) pairs, got {item!r}")
            pairs.append((i, m))
        ids = [i for i, _ in pairs]
        twice = sorted(i for i, n in Counter(ids).items() if n > 1)
        if twice:
            raise ValueError(f"materials: atom ID(s) {', '.join(map(str, twice))} given twice")
        check_ids(ids, self.grains)
        object.__setattr__(self, "materials", tuple(sorted(pairs)))

    def atom_types(self) -> list[Material]:
        """The materials a materials file adds as atom types, in order: type ``base + k + 1``
        is entry k, ``base`` the packing's own types (1, or a stored packing's)."""
        if self.materials is None:
            return []
        return [m for m in distinct([m for _, m in self.materials]) if m != self.material]

    def _resolve_layout(self) -> None:
        """Fill ``lattice``, ``across`` and ``rows``: the defaults, or what the stored packing
        holds, which any of them given must agree with."""
        if self.packing is None:
            for name, default in (("lattice", "hex"), ("across", 9), ("rows", 9)):
                if getattr(self, name) is None:
                    object.__setattr__(self, name, default)
            return
        check_packing_file(self.packing)
        held = read_packing(self.packing)
        layout = held.layout(self.radius)
        if self.lattice is not None and self.lattice not in layout.lattices:
            raise ValueError(f"{self.packing!r} holds a {' or '.join(layout.lattices)} packing, "
                             f"not lattice {self.lattice!r}")
        lattice = self.lattice or layout.lattices[0]
        across, rows = self.across, self.rows
        if lattice == "random":             # what counts is the number of grains
            if across is None and rows is None:
                across, rows = layout.across, layout.rows
            elif across is None:
                across = held.grains // rows
            elif rows is None:
                rows = held.grains // across
            if across * rows != held.grains:
                raise ValueError(f"{self.packing!r} holds {held.grains} grains, but across * "
                                 f"rows = {across} * {rows} = {across * rows}")
        else:
            held_radius = float(held.radius.max())      # a lattice's beads are equal
            if abs(held_radius - self.radius) > 1e-9 * held_radius:
                raise ValueError(f"{self.packing!r} holds beads of radius {held_radius:.10g} m, "
                                 f"not radius {self.radius:.10g} m: give radius "
                                 f"{held_radius:.10g} (--radius)")
            for name, value in (("across", layout.across), ("rows", layout.rows)):
                if getattr(self, name) not in (None, value):
                    raise ValueError(f"{self.packing!r} holds a {lattice} lattice of "
                                     f"{layout.across} beads across and {layout.rows} rows, "
                                     f"not {name} = {getattr(self, name)}")
            across, rows = layout.across, layout.rows
        object.__setattr__(self, "lattice", lattice)
        object.__setattr__(self, "across", across)
        object.__setattr__(self, "rows", rows)

    def _check_striker(self) -> None:
        """The striker's own radius and material, if given, and its reach across a periodic
        packing."""
        self._check_striker_body()
        rs = self.striker_radius
        assert self.across is not None
        width = 2.0 * self.radius * self.across
        if rs is not None and self.periodic_across and self.radius + rs >= width / 2.0:
            raise ValueError(f"striker_radius {rs} m reaches across the periodic packing "
                             f"({width:.6g} m wide): R + striker_radius must stay below half "
                             "its width, or the striker would touch two images of one bead")

    @property
    def steps(self) -> int:
        """Number of time steps of the run."""
        assert self.dt is not None
        return round(self.t_end / self.dt)

    def impact_load(self) -> ImpactLoad:
        """What the time-step rule needs: the loaded bead against a neighbour (a striker of the
        beads' radius against the bead it hits), and the pulse or the striker's speed, scaled
        by ``sqrt(load_share())``.

        The rule estimates the peak force at contact 1 of a chain, whose loaded bead meets one
        neighbour; a lattice's loaded bead (or row, or striker) may share its energy among
        several contacts at an angle (:meth:`load_share`), and the load given to the rule is the
        chain's pulse (or speed) that puts the same energy into one contact: ``P sqrt(share)``
        with the same ``T`` (the impulse, so the collision's energy, scales by the share) or
        ``v sqrt(share)``. The rule's cap for slow pulses, ``P``, becomes ``P sqrt(share)``: for
        a hexagonal bead load 0.77 P, above the static force P / sqrt(3) of its two contacts,
        so on the safe side.
        """
        pairs = np.array([[self.radius, self.radius]])
        if self.lattice == "random":      # the smallest beads meet the stiffest contacts
            small = self.radius * (1.0 - self.polydispersity)
            if self.packing is not None:    # (those it holds, whatever polydispersity says)
                small = min(small, float(read_packing(self.packing).radius.min()))
            pairs = np.array([[self.radius, self.radius], [small, small]])
        scale = math.sqrt(self.load_share())
        if self.load == "striker" and self.striker_radius is not None:
            # row 0: the striker against the bead it hits
            pairs = np.vstack([[self.striker_radius, self.radius], pairs])
        materials = None
        if self.atom_types():
            # beads of other materials: every pair of the packing's materials, among its
            # smallest beads, so that the stiffest contact that can occur is among the rows
            kinds = [self.material, *self.atom_types()]
            combos = [(a, b) for k, a in enumerate(kinds) for b in kinds[k:]]
            small = float(pairs[:, 1].min())
            materials = tuple([(self.material, self.material)] * len(pairs) + combos)
            pairs = np.vstack([pairs, np.full((len(combos), 2), small)])
        if self.load == "striker":
            assert self.v is not None
            return ImpactLoad(self.law(), self.material, pairs, 0.0, 0.0, speed=self.v * scale,
                              materials=materials)
        assert self.P is not None and self.T is not None
        return ImpactLoad(self.law(), self.material, pairs, float(self.P) * scale, float(self.T),
                          materials=materials)

    def load_share(self) -> float:
        """The most loaded contact's energy at the load, as a fraction of a chain's contact 1.

        In a chain the loaded bead (speed v from the pulse's impulse, or a striker's) meets one
        bead, and the two-bead collision puts ``m v^2 / 4`` into their contact (equal beads).
        Here the loaded body meets the beads ahead of it (initially at rest, free during the
        collision, as the chain's estimate assumes) along unit normals ``n_j`` with
        ``n_j . d > 0`` (``d`` the load's direction). When every contact has stopped closing
        (a perfectly plastic collision), the body moves at ``u = m M^-1 v d``,
        ``M = m I + sum_j m n_j n_j^T``, contact j has passed the impulse
        ``J_j = m u . n_j`` and taken the energy ``J_j (v d . n_j) / 2`` (the energy of a plastic
        impulse; the shares add up to the collision's loss). The share is the largest of these
        over ``m v^2 / 4``:

        - a bead load along +y on row 0 of a hexagonal lattice: two contacts at 30 degrees
          from +y, ``u = v / 2.5``, share 3/5 (0.6); a square lattice: one contact ahead, 1;
        - a striker: 1 if it meets one bead (odd ``across``), 3/5 if two (even ``across``: at
          30 degrees either side of its path, as a hexagonal bead load). A striker of another
          radius ``R_s`` or density meets them at ``asin(R / (R + R_s))``; the collision
          above with its mass ``m_s`` (``M = m_s I + sum_j m n_j n_j^T``, ``u = m_s M^-1 v d``)
          gives the contacts' energies, and the share is the largest over the rule's own
          estimate for the pair, ``v^2 / 2`` times the reduced mass of a striker of the beads'
          density (:func:`granwave.core.timestep.expected_peak_force`), so the rule sees the
          striker's real energy; random and stored packings: the one contact ahead;
        - a row load: row 0 against row 1 is the 1-D collision of two rows (no bead moves
          across), whose energy, that of a chain's pair of beads, goes into every contact of a
          bead ahead: 1/2 for a periodic hexagonal strip (two contacts per bead), 1 for a
          square lattice; a free hexagonal row's end beads meet one bead ahead each, which as a
          bead load gives 3/4 (its neighbour is also pushed by the next bead of row 0, so 3/4
          bounds it);
        - 1 (the chain's, on the safe side) for random and stored packings, whose geometry
          at the load is not known before the run, and wherever no bead lies ahead.
        """
        if self.load == "striker" and (self.striker_radius is not None
                                       or self.striker_material is not None):
            return self._striker_share()
        if self.lattice == "random" or self.packing is not None:
            return 1.0
        hexagonal = self.lattice == "hex"
        if self.load == "row":
            if self.rows < 2 or not hexagonal:
                return 1.0
            return 0.5 if self.periodic_across else (0.75 if self.across >= 2 else 1.0)
        if self.load == "striker":
            if self.across % 2 == 1:
                return 1.0
            return _plastic_share([(-0.5, math.sqrt(3.0) / 2.0), (0.5, math.sqrt(3.0) / 2.0)],
                                  (0.0, 1.0))
        # a bead load: row 0's bead i and its lattice neighbours
        i = (self.across - 1) // 2
        normals = []
        if i + 1 < self.across:
            normals.append((1.0, 0.0))
        if i >= 1:
            normals.append((-1.0, 0.0))
        if self.rows >= 2:
            if not hexagonal:
                normals.append((0.0, 1.0))
            else:               # row 1 at (k + 1/2) a, k < across - 1 (all k when periodic)
                up = math.sqrt(3.0) / 2.0
                if self.periodic_across or i <= self.across - 2:
                    normals.append((0.5, up))
                if self.periodic_across or i >= 1:
                    normals.append((-0.5, up))
        angle = math.radians(self.direction)
        return _plastic_share(normals, (math.cos(angle), math.sin(angle)))

    def _striker_share(self) -> float:
        """:meth:`load_share` of a striker of its own radius or material."""
        rs = self.radius if self.striker_radius is None else float(self.striker_radius)
        ratio = float(self.striker_mat.bead_mass(rs) / self.material.bead_mass(self.radius))
        rule = (rs / self.radius) ** 3                  # the rule's: the beads' density
        normals = [(0.0, 1.0)]
        if self.lattice != "random" and self.packing is None and self.across % 2 == 0:
            sin = self.radius / (self.radius + rs)
            cos = math.sqrt(1.0 - sin**2)
            normals = [(-sin, cos), (sin, cos)]
        n = np.array(normals)
        d = np.array([0.0, 1.0])
        u = np.linalg.solve(ratio * np.eye(2) + n.T @ n, ratio * d)     # u / v
        energy = 0.5 * (n @ u) * (n @ d)                 # over m v^2, m a bead's mass
        return float(energy.max() / (0.5 * rule / (1.0 + rule)))

    def variables(self, out: str, packing: str | None = None) -> dict[str, str]:
        """The ``-var`` settings of ``inputs/packing.in`` for this scene, writing into ``out``.

        ``packing`` is the data file to read (the scene's own, or a prepared random packing);
        for a data file the load settings (rmax, ylow, load_id, ystrike) come from its beads
        (:func:`granwave.packing.stored.load_variables`).
        """
        m = self.material
        data = packing or self.packing
        loading = (load_variables(read_packing(data), self.load, self.striker_radius,
                                  wall=self.wall is not None)
                   if data else {})
        values: dict[str, Any] = {
            "lattice": "data" if data else self.lattice, "nx": self.across, "ny": self.rows,
            "periodic": int(self.periodic_across), "packing": data or "none",
            "R": self.radius, "rho": m.rho, "E": m.E, "nu": m.nu, "sigma_y": m.sigma_y,
            "model": self.model, "pag_form": self.pag_form, "load": self.load,
            "P": self.P if self.P is not None else 0.0,
            "T": self.T if self.T is not None else 1.0,
            "direction": self.direction, "v": self.v if self.v is not None else 0.0,
            "dt": self.dt, "t_end": self.t_end, "thermo_every": self.thermo_every,
            "dump_every": self.sample_every, "atoms_every": self.atoms_every, "out": out,
        }
        if self.striker_radius is not None:
            values["Rs"] = float(self.striker_radius)
        if self.striker_material is not None:
            s = self.striker_material
            values.update({"rho_s": s.rho, "E_s": s.E, "nu_s": s.nu, "sigma_y_s": s.sigma_y})
        if self.atom_types():
            # the materials' types: granwave.packing.materials.write_materials writes the file
            values.update({"materials": f"{out}/materials.in",
                           "mtypes": len(self.atom_types())})
        strings = {k: repr(v) if isinstance(v, float) else str(v) for k, v in values.items()}
        strings.update(wall_variables(self.wall))
        if self.adaptive:
            strings.update(adaptive_step(self.impact_load(), self.target_error,
                                         self.dt).variables())
        return {**strings, **loading}

    def to_dict(self) -> dict[str, Any]:
        """All parameters, as plain data; the striker's radius and material only if given."""
        data = super().to_dict()
        for name in STRIKER_FIELDS:
            if data[name] is None:
                del data[name]
        if self.materials is None:
            del data["materials"]
        else:
            data["materials"] = [{"id": i, "material": asdict(m)} for i, m in self.materials]
        if self.preparation == "compress":     # as before the choice existed (stored keys)
            del data["preparation"]
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PackingScene:
        """Inverse of :meth:`to_dict` (validated again)."""
        data = dict(data)
        if data.get("materials") is not None:
            data["materials"] = tuple((int(e["id"]), Material(**e["material"]))
                                      for e in data["materials"])
        return super().from_dict(data)

    @property
    def grains(self) -> int:
        """Beads of the packing (without a striker), as the input builds them (a stored one's
        layout, read by :meth:`_resolve_layout`, gives the same count)."""
        if self.lattice == "hex" and not self.periodic_across:
            return (self.rows + 1) // 2 * self.across + self.rows // 2 * (self.across - 1)
        return self.across * self.rows

    def _check_random(self) -> None:
        """What a random packing needs beyond the common checks."""
        if self.across * self.rows < 2:
            raise ValueError(f"a random packing needs across * rows >= 2 grains, got "
                             f"{self.across} * {self.rows}")
        if self.periodic_across and self.across <= 2.0 * (1.0 + self.polydispersity):
            raise ValueError(
                f"a periodic random packing is across = {self.across} mean diameters wide, "
                f"which must exceed two of the largest diameters, 2 (1 + polydispersity) = "
                f"{2.0 * (1.0 + self.polydispersity):g}: contacts are keyed by atom ID, so a "
                "bead must not touch two images of one neighbour")


def _plastic_share(normals: list[tuple[float, float]], direction: tuple[float, float]) -> float:
    """The largest contact energy of a plastic collision, over a chain's (:meth:`PackingScene.
    load_share`): a bead moving along the unit ``direction`` meets equal beads at rest along the
    unit ``normals``; those with ``n . d <= 0`` are not compressed. 1 if none is."""
    d = np.asarray(direction, dtype=float)
    n = np.array([v for v in normals if float(np.dot(v, d)) > 1e-12], dtype=float)
    if n.size == 0:
        return 1.0
    mass = np.eye(2) + n.T @ n                  # M / m
    u = np.linalg.solve(mass, d)                # u / v
    energy = 0.5 * (n @ u) * (n @ d)            # J_j (v d . n_j) / 2, over m v^2
    return float(energy.max() / 0.25)

"""A reference solution of the 1-D bead chain that does not use LAMMPS' integrator.

The chain of ``inputs/chain.in`` (Pal, Awasthi & Geubelle 2013, Sect. 3.1, Eqs. 18-21)::

    m_i u_i'' = F(alpha_{i-1,i}) - F(alpha_{i,i+1}),   m_1 u_1'' = f(t) - F(alpha_{1,2}),
    alpha_{i,i+1} = u_i - u_{i+1} - gap   (beads placed just touching, or ``gap`` apart, as
                                           ``inputs/chain.in`` does by 1e-10 diameters),
    f(t) = P sin(pi t / T) for 0 <= t <= T, 0 after,

integrated by an adaptive 8th-order Runge-Kutta method (scipy's DOP853) at tight tolerances.
The contact force is the very law of the pair style, evaluated by the same C++ header through
:class:`granwave.core.law.ContactLaw`, one vectorised call per right-hand side evaluation.

State and memory
----------------
The state is ``(alpha_k, v_i, alpha_max_k, W)``: contact overlaps instead of bead displacements
(``alpha_k' = v_k - v_{k+1}``, so small overlaps far down the chain are not differences of large
displacements), bead velocities, the largest overlap of each contact, and the work done by the
pulse (``W' = f(t) v_1``); a wall adds its impulse ``J``. The law's memory is carried as a
state variable with::

    alpha_max' = max(alpha', 0)   if alpha >= alpha_max,   0 otherwise,

whose solution is exactly ``alpha_max(t) = max(0, max_{s <= t} alpha(s))``. The alternative,
integrating in short windows with ``alpha_max`` frozen inside each window and updated between
windows, is wrong whenever a contact turns from loading to unloading inside a window (the law
then unloads along the loading curve instead of along the branch from the turning point), so
its error depends on the window length and would need a convergence study of its own. With the
extra state, the right-hand side stays continuous in the state at a turning point (there
``alpha' = 0``, so ``alpha_max'`` switches off continuously, and the branch meets the loading
curve at ``alpha_max``); only its derivatives jump, which the integrator's error control
resolves. The printed PAG law has two real force discontinuities (+0.31 % at yield, -1.6 % at
the area-law switch): the error control shrinks the step onto them as well, and the convergence
checks (:func:`solve_scene` at smaller tolerances) show that it suffices.

The pulse switches off at ``T`` with a kink in ``f(t)``; ``[0, T]`` and ``[T, t_end]`` are
integrated separately.

Unlike beads, strikers and walls
--------------------------------
Every bead has its own mass and every contact its own R* and law
(:meth:`ChainModel.from_beads`): a contact of two materials mixes them as gran/ep does (E*
from both, the smaller sigma_y; :mod:`granwave.chain.reference_beads`), and the force of
contacts of one law is one call of that law. A striker is one more bead, bead 0, in front of
bead 1 with the neighbours' gap, starting at its speed; the work is then its initial kinetic
energy, as ``inputs/chain.in`` counts it. A wall is one more contact, of the last bead with a
fixed flat wall (``R* = R_N``; a rigid wall adds no compliance to E*)::

    alpha_w = u_N - gap_w,   m_N u_N'' = F(alpha_{N-1,N}) - F_w(alpha_w),   J' = F_w,

with the wall's impulse ``J`` a state variable of its own, so that ``J`` against the change of
the beads' momentum checks the integration; its memory, peak, energy and dissipation are those
of any contact (the last column of every per-contact result).

Rows of beads
-------------
The same equations describe a plane wave across a periodic strip of a lattice (every bead of a
row moves alike, along the wave): "bead" i is then any bead of row i, and contact k is each of
the ``z`` contacts a bead of row k has with row k + 1, whose centres are offset by ``s`` across
and ``h`` along the wave (:class:`RowGeometry`). The state variable of a contact is then the
approach ``Delta_k = u_k - u_{k+1}`` instead of the overlap, and::

    alpha_k = d - sqrt(s^2 + (h - Delta_k)^2),
    m u_k'' = z F(alpha_{k-1}) c_{k-1} - z F(alpha_k) c_k,   c_k = d alpha_k / d Delta_k
                                                                 = (h - Delta_k) / r_k,

with ``r_k`` the centre distance: the component along the wave of the ``z`` contact forces,
which derives from the potential ``z U(alpha_k)``. As ``alpha`` grows with ``Delta``
(``c > 0``), both turn at the same instants, and the memory is kept on ``Delta``. The chain is
the special case ``s = 0`` with the overlap itself as state (:attr:`ChainModel.geometry` None,
left exactly as it was).

Peaks and arrivals
------------------
The force at a contact never exceeds the loading force at its current ``alpha_max``, and the
contact passed every overlap up to ``alpha_max`` on its loading curve; so the largest force a
contact ever carried is ``sup F_load`` over ``[0, alpha_max(t_end)]``
(:func:`granwave.core.peaks.peak_force`), exact and free of any sampling error. The arrival of
the leading front is the first time the force exceeds a fraction (1 %) of the contact's peak, as in
:meth:`granwave.chain.ChainResult.arrival_times`: the first time ``alpha`` reaches the overlap
of that force on the loading curve, found on the quintic Hermite interpolant of ``alpha``
(value, rate and acceleration at the integrator's steps).
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import DOP853
from scipy.optimize import brentq

from granwave.chain.reference_beads import (
    WALL_ID,
    Striker,
    Wall,
    bead_materials,
    law_key,
    mixed_law,
)
from granwave.chain.reference_rows import RowGeometry
from granwave.chain.scene import ChainScene
from granwave.core.law import ContactLaw
from granwave.core.material import Material, reduced
from granwave.core.peaks import peak_force, peak_forces
from granwave.core.plugin import input_path

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


# default relative tolerance (the reference's convergence: docs/accuracy.md, "The chain
# reference"; tests/test_reference.py::test_tolerance_convergence)
DEFAULT_RTOL = 1e-10

# a turning point is a new maximum only if alpha exceeds the remembered one by this (x alpha_y)
_TURN_MARGIN = 1e-12


@dataclass(frozen=True)
class ChainModel:
    """The ODE system of a bead chain: masses, contacts, laws and load.

    Contacts ``k = 0 .. n - 2`` join beads ``k`` and ``k + 1``; with ``wall``, contact
    ``n - 1`` joins the last bead to a fixed wall behind it (module docstring, "Strikers and
    walls").

    Parameters
    ----------
    masses : array_like, shape (n,)
        Bead masses (kg), bead 1 (or the striker) first.
    rstar : array_like, shape (contacts,)
        Effective radius R* of each contact (m): ``n - 1``, plus the wall's (the last bead's
        radius) with ``wall``.
    law : ContactLaw, optional
        The contact law of every contact (one material). Give it or ``laws``.
    P, T : float
        Amplitude (N) and duration (s) of the half-sine force on bead 1; ``P = 0`` for none.
    v0 : array_like, shape (n,), optional
        Initial bead velocities (m/s); zero by default.
    gap : float or array_like, shape (contacts,)
        Initial gap of every contact (or of each, m): its overlap starts at ``-gap``.
    geometry : RowGeometry, optional
        Beads that stand for rows of a lattice, their contacts offset (module docstring,
        "Rows of beads"); the rest gap is then the geometry's (``gap`` must be 0). None: a
        chain, contacts along its axis, the overlap itself the state.
    laws : sequence of ContactLaw, optional
        The law of each contact (beads of different materials), instead of ``law``; if they
        are all the same law, it becomes ``law`` (and ``laws`` None), else ``law`` is None.
    wall : bool
        Whether the last contact is the last bead's with a fixed wall (a chain only).
    striker : bool
        Whether bead 0 is a striker (``inputs/chain.in``'s atom N+1): only for
        :meth:`contact_pairs`, the atom IDs of the contacts; the equations are the same.
    """

    masses: FloatArray
    rstar: FloatArray
    law: ContactLaw | None = None
    P: float = 0.0
    T: float = 1.0
    v0: FloatArray | None = None
    gap: float | FloatArray = 0.0
    geometry: RowGeometry | None = None
    laws: tuple[ContactLaw, ...] | None = None
    wall: bool = False
    striker: bool = False
    # contacts by law: (law, their indices, whether their R* are all equal)
    _groups: tuple[tuple[ContactLaw, IntArray, bool], ...] = field(
        default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        m = np.asarray(self.masses, dtype=float)
        r = np.asarray(self.rstar, dtype=float)
        nc = m.size - 1 + int(self.wall)
        if m.ndim != 1 or nc < 1 or np.any(~(m > 0)):
            raise ValueError("masses must be a 1-D array of positive values, at least 2 (or 1 "
                             "before a wall)")
        if r.shape != (nc,) or np.any(~(r > 0)):
            raise ValueError(f"rstar must hold {nc} positive values, got shape {r.shape}")
        if not self.T > 0:
            raise ValueError(f"pulse duration T must be > 0, got {self.T}")
        gap = np.asarray(self.gap, dtype=float)
        if gap.ndim != 0 and gap.shape != (nc,):
            raise ValueError(f"gap must be one value or {nc}, got shape {gap.shape}")
        if not np.all(gap >= 0):
            raise ValueError(f"gap must be >= 0, got {self.gap}")
        if self.geometry is not None and np.any(gap != 0.0):
            raise ValueError(f"a model with a geometry takes its gap from it, got gap = "
                             f"{self.gap}")
        if self.geometry is not None and self.wall:
            raise ValueError("a wall is a chain's: a model with a geometry takes none")
        object.__setattr__(self, "masses", m)
        object.__setattr__(self, "rstar", r)
        if gap.ndim != 0:
            object.__setattr__(self, "gap", gap)
        if self.v0 is not None:
            v = np.asarray(self.v0, dtype=float)
            if v.shape != m.shape:
                raise ValueError(f"v0 must have shape {m.shape}, got {v.shape}")
            object.__setattr__(self, "v0", v)
        self._set_laws(nc)

    def _set_laws(self, nc: int) -> None:
        """``law`` or ``laws`` checked, and the contacts grouped by law."""
        if (self.law is None) == (self.laws is None):
            raise ValueError("give the contact law as law (all contacts) or laws (each)")
        if self.laws is not None:
            laws = tuple(self.laws)
            if len(laws) != nc or not all(isinstance(x, ContactLaw) for x in laws):
                raise ValueError(f"laws must hold {nc} ContactLaw, got {len(laws)}")
            keys = [law_key(x) for x in laws]
            if len(set(keys)) == 1:        # one law after all: the one-law code paths
                object.__setattr__(self, "law", laws[0])
                object.__setattr__(self, "laws", None)
                return
            object.__setattr__(self, "laws", laws)
            groups = []
            for key in dict.fromkeys(keys):
                idx = np.array([k for k in range(nc) if keys[k] == key], dtype=np.int64)
                r = self.rstar[idx]
                groups.append((laws[int(idx[0])], idx, bool(np.all(r == r[0]))))
            object.__setattr__(self, "_groups", tuple(groups))

    @classmethod
    def from_beads(cls, radii: ArrayLike, materials: Material | str | Sequence[Material | str],
                   model: str = "pag", pag_form: str = "printed", *,
                   striker: Striker | None = None, wall: Wall | None = None,
                   P: float = 0.0, T: float = 1.0, gap: float | None = None,
                   thornton_pressure: str = "p_y") -> ChainModel:
        """A chain of beads of their own radii and materials, with a striker and a wall.

        Parameters
        ----------
        radii : array_like, shape (N,)
            Bead radii (m), bead 1 (the loaded end) first.
        materials : Material, str or sequence of them
            One material for every bead, or one per bead (names of
            :data:`~granwave.core.material.MATERIALS` allowed).
        model, pag_form, thornton_pressure : str
            The contact model and its options, as in ``pair_style gran/ep``.
        striker : Striker, optional
            One more bead in front of bead 1 (model bead 0; ``inputs/chain.in``'s atom N+1),
            moving at ``striker.v``; no pulse then.
        wall : Wall, optional
            A fixed flat wall behind bead N: ``R* = R_N``, E* from bead and wall (rigid: the
            bead's alone), the bead's law.
        P, T : float
            Half-sine force on bead 1 (N, s); ``P = 0`` for none.
        gap : float, optional
            Gap between neighbours (m); default that of ``inputs/chain.in``, ``gap_rel * 2 R_1``
            (:func:`chain_gap_rel`). The striker has the same, the wall ``wall.gap`` or the same.

        Masses are ``4/3 pi R^3 rho``; the contact of two materials mixes them as gran/ep does
        (:func:`~granwave.chain.reference_beads.mixed_law`).
        """
        r = np.atleast_1d(np.asarray(radii, dtype=float))
        if r.ndim != 1 or r.size < 1 or np.any(~(r > 0)):
            raise ValueError(f"radii must be a 1-D list of radii > 0 (m), got {radii!r}")
        if striker is not None and P != 0.0:
            raise ValueError(f"a striker load takes no pulse, got P = {P}")
        mats = bead_materials(materials, r.size)
        if gap is None:
            gap = chain_gap_rel() * 2.0 * float(r[0])
        if striker is not None:
            r = np.r_[striker.radius, r]
            mats = [striker.mat, *mats]
        masses = np.empty(r.size)
        for mat in dict.fromkeys(mats):
            idx = np.array([i for i, x in enumerate(mats) if x == mat])
            masses[idx] = mat.bead_mass(r[idx])
        pairs = [(mats[k], mats[k + 1]) for k in range(r.size - 1)]
        rstar = reduced(r[:-1], r[1:])
        gaps: float | FloatArray = gap
        if wall is not None:
            pairs.append((mats[-1], wall.mat))
            rstar = np.r_[rstar, r[-1]]
            if wall.gap is not None and wall.gap != gap:
                gaps = np.r_[np.full(r.size - 1, gap), wall.gap]
        laws = tuple(mixed_law(a, b, model, pag_form, thornton_pressure) for a, b in pairs)
        v0 = None if striker is None else np.r_[striker.v, np.zeros(r.size - 1)]
        return cls(masses=masses, rstar=rstar, laws=laws, P=P, T=T, v0=v0, gap=gaps,
                   wall=wall is not None, striker=striker is not None)

    @classmethod
    def from_scene(cls, scene: ChainScene) -> ChainModel:
        """The chain of a :class:`~granwave.chain.ChainScene` (as ``inputs/chain.in`` builds it).

        Masses are ``4/3 pi R^3 rho`` (``atom_style sphere`` with ``set density``); the initial
        gap is ``gap_rel * 2 R`` with the default ``gap_rel`` of ``inputs/chain.in``, which a
        scene does not set (:func:`chain_gap_rel`). A striker scene's striker is bead 0, just
        touching bead 1 with the same gap, its contact mixed (:meth:`from_beads`).
        """
        gap = chain_gap_rel() * 2.0 * scene.radius
        if scene.striker:
            assert scene.v is not None
            return cls.from_beads(scene.radii(), scene.material, scene.model, scene.pag_form,
                                  striker=Striker(scene.striker_r, scene.striker_mat, scene.v),
                                  gap=gap)
        r = np.asarray(scene.radii(), dtype=float)
        return cls(masses=scene.material.bead_mass(r), rstar=reduced(r[:-1], r[1:]),
                   law=scene.law(),
                   P=scene.amplitude, T=scene.T, gap=gap)

    @property
    def n_beads(self) -> int:
        """Number of beads (the striker counted)."""
        return int(self.masses.size)

    @property
    def n_contacts(self) -> int:
        """Number of contacts: ``n_beads - 1``, and the wall's."""
        return int(self.rstar.size)

    @property
    def contacts_per_bead(self) -> int:
        """Contacts each bead has with the next one (row): 1 for a chain, ``geometry.z``."""
        return 1 if self.geometry is None else self.geometry.z

    def contact_law(self, k: int) -> ContactLaw:
        """The law of contact ``k`` (0-based; -1: the last, the wall's with a wall)."""
        if self.laws is not None:
            return self.laws[k]
        assert self.law is not None
        return self.law

    @property
    def bead_contacts(self) -> slice:
        """The contacts between beads 1..N (neither the striker's nor the wall's), in the
        order of :meth:`granwave.chain.ChainResult.peak_forces`."""
        return slice(int(self.striker), self.n_beads - 1)

    def contact_pairs(self) -> NDArray[np.int64]:
        """Atom IDs of each contact as ``inputs/chain.in`` numbers them, shape (contacts, 2):
        beads 1..N from the loaded end, the striker N+1, the wall :data:`WALL_ID` (0)."""
        n = self.n_beads - int(self.striker)
        ids = np.arange(1, n + 1, dtype=np.int64)
        rows = [np.column_stack([ids[:-1], ids[1:]])]
        if self.striker:
            rows.insert(0, np.array([[1, n + 1]], dtype=np.int64))
        if self.wall:
            rows.append(np.array([[WALL_ID, n]], dtype=np.int64))
        return np.vstack(rows)

    def rest_state(self) -> float | FloatArray:
        """The state variable of every contact at rest: ``-gap``, or 0 (no approach)."""
        return -self.gap if self.geometry is None else 0.0

    def touch_state(self) -> float:
        """The state variable at first touch (zero overlap)."""
        return 0.0 if self.geometry is None else self.geometry.touch()

    def overlap(self, x: FloatArray) -> FloatArray:
        """Overlaps of contacts in state ``x`` (the state itself for a chain)."""
        return x if self.geometry is None else self.geometry.overlap(x)

    def axial_force(self, x: FloatArray, f: FloatArray) -> FloatArray:
        """Force along the axis between two beads (rows) from the contact force ``f``.

        ``f`` itself for a chain; ``z f c`` (:meth:`RowGeometry.slope`) for rows.
        """
        if self.geometry is None:
            return f
        return self.geometry.z * f * self.geometry.slope(x)

    @property
    def uniform(self) -> bool:
        """Whether all contacts have the same R* (then the law is called with it directly)."""
        return bool(np.all(self.rstar == self.rstar[0]))

    def alpha_scale(self) -> float:
        """The overlap scale of the tolerances: alpha_y of the smallest contact (1e-4 R* for
        hertz), the smallest over the laws."""
        if self.law is not None:
            rmin = float(self.rstar.min())
            return self.law.alpha_y(rmin) if self.law.model != "hertz" else 1e-4 * rmin
        return min(law.alpha_y(float(self.rstar[idx].min())) if law.model != "hertz"
                   else 1e-4 * float(self.rstar[idx].min()) for law, idx, _ in self._groups)

    def pulse(self, t: float) -> float:
        """The force on bead 1 at time ``t`` (N), Eq. 21."""
        return self.P * math.sin(math.pi * t / self.T) if 0.0 <= t <= self.T else 0.0

    def force(self, alpha: FloatArray, alpha_max: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Force and elastic energy of every contact in state (alpha, alpha_max).

        For unequal R* the law is evaluated at R* = 1 and scaled: every length of the law is
        proportional to R* at fixed E*, sigma_y (alpha_y = k_y R*), its forces to R*^2 and
        energies to R*^3, so ``F(alpha; R*) = R*^2 F(alpha / R*; 1)`` (checked against direct
        calls in ``tests/test_reference.py``). Contacts of unlike laws are evaluated by law,
        each group as one law.
        """
        if self.law is not None:
            return _law_force(self.law, self.rstar, self.uniform, alpha, alpha_max)
        f = np.empty_like(alpha, dtype=float)
        u = np.empty_like(alpha, dtype=float)
        for law, idx, same in self._groups:
            f[idx], u[idx] = _law_force(law, self.rstar[idx], same, alpha[idx], alpha_max[idx])
        return f, u

    def loading_force(self, k: int, alpha: ArrayLike) -> FloatArray:
        """Force on the first-loading curve of contact ``k`` (0-based)."""
        return self.contact_law(k).loading_force(float(self.rstar[k]), alpha)

    def dissipation(self, alpha_max: FloatArray) -> FloatArray:
        """Energy dissipated by each contact whose largest overlap is ``alpha_max`` (J).

        Exactly zero for contacts that never yielded (and for ``hertz``), as in the pair style,
        instead of the rounding-level difference of loading and unloading work.
        """
        am = np.asarray(alpha_max, dtype=float)
        if self.law is not None:
            return _law_dissipation(self.law, self.rstar, self.uniform, am)
        out = np.empty_like(am)
        for law, idx, same in self._groups:
            out[idx] = _law_dissipation(law, self.rstar[idx], same, am[idx])
        return out


def _law_force(law: ContactLaw, r: FloatArray, same: bool, alpha: FloatArray,
               alpha_max: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Force and energy of contacts of one law with radii ``r`` (all equal if ``same``)."""
    if same:
        return law.force(float(r[0]), alpha, alpha_max)
    f, u = law.force(1.0, alpha / r, alpha_max / r)
    return f * r**2, u * r**3


def _law_dissipation(law: ContactLaw, r: FloatArray, same: bool, am: FloatArray) -> FloatArray:
    """Dissipation of contacts of one law with radii ``r`` (all equal if ``same``)."""
    if law.model == "hertz":
        return np.zeros_like(am)
    if same:
        d = law.dissipation(float(r[0]), am)
    else:
        d = law.dissipation(1.0, am / r) * r**3
    yielded = am > law.alpha_y(1.0) * r
    return np.where(yielded, d, 0.0)


def chain_gap_rel() -> float:
    """Default initial gap of ``inputs/chain.in`` between neighbours, in diameters of bead 1.

    Read from the input's ``variable gap_rel index ...`` line (0 if it has none: beads
    just touching).
    """
    return input_gap_rel("chain.in")


def input_gap_rel(name: str) -> float:
    """Default ``gap_rel`` of the installed input ``name`` (0 if it sets none).

    The ``variable gap_rel index ...`` line of ``inputs/chain.in`` or ``inputs/packing.in``:
    the gap between neighbours, in diameters.
    """
    text = Path(input_path(name)).read_text()
    found = re.search(r"^variable\s+gap_rel\s+index\s+(\S+)", text, re.MULTILINE)
    return float(found.group(1)) if found else 0.0


def _hermite5(s: FloatArray | float, h: float, p0: float, d0: float, a0: float,
              p1: float, d1: float, a1: float) -> FloatArray | float:
    """Quintic Hermite interpolant on [0, 1] from values, first and second derivatives."""
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5
    h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5
    h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    h3 = 0.5 * s3 - s4 + 0.5 * s5
    h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5
    h5 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5
    return (p0 * h0 + h * d0 * h1 + h * h * a0 * h2 + h * h * a1 * h3 + h * d1 * h4 + p1 * h5)


@dataclass
class ReferenceResult:
    """The reference solution at the integrator's accepted steps.

    Attributes
    ----------
    model : ChainModel
        What was integrated.
    t : ndarray, shape (steps,)
        Times of the accepted steps, 0 first (s).
    alpha, alpha_dot, alpha_ddot : ndarray, shape (steps, contacts)
        Overlap of each contact (m), its rate (m/s) and acceleration (m/s^2); with a wall,
        the last column is the wall's contact.
    alpha_max : ndarray, shape (steps, contacts)
        Largest overlap of each contact so far (m).
    v : ndarray, shape (steps, n_beads)
        Bead velocities (m/s).
    work : ndarray, shape (steps,)
        Work done by the pulse (J).
    rtol : float
        Relative tolerance used.
    evaluations : int
        Right-hand side evaluations.
    events : int
        Turning points located (restarts of the integrator).
    wall : float
        Wall time of the integration (s).
    impulse : ndarray, shape (steps,), optional
        With a wall: the impulse the wall has taken, the time integral of its force (N s),
        integrated as a state variable of its own.
    """

    model: ChainModel
    t: FloatArray
    alpha: FloatArray
    alpha_dot: FloatArray
    alpha_ddot: FloatArray
    alpha_max: FloatArray
    v: FloatArray
    work: FloatArray
    rtol: float
    evaluations: int
    wall: float
    events: int = 0
    impulse: FloatArray | None = None
    _peaks: FloatArray | None = field(default=None, repr=False)

    def peak_forces(self) -> FloatArray:
        """Largest force each contact ever carried (N), from its final ``alpha_max``."""
        if self._peaks is None:
            m = self.model
            if m.law is not None:
                self._peaks = peak_forces(m.law, m.rstar, self.alpha_max[-1])
            else:
                self._peaks = np.array([peak_force(m.contact_law(k), float(m.rstar[k]),
                                                   float(self.alpha_max[-1, k]))
                                        for k in range(m.n_contacts)])
        return self._peaks

    def _need_wall(self) -> None:
        if not self.model.wall:
            raise ValueError("this chain has no wall")

    def wall_force(self) -> FloatArray:
        """Force of the wall on the last bead at every step, :attr:`t` (N)."""
        self._need_wall()
        m = self.model
        f, _ = m.contact_law(-1).force(float(m.rstar[-1]), self.alpha[:, -1],
                                       self.alpha_max[:, -1])
        return f

    def wall_peak_force(self) -> float:
        """Largest force the wall took (N), exact from its largest overlap."""
        self._need_wall()
        return float(self.peak_forces()[-1])

    def wall_impulse(self) -> float:
        """Impulse the wall took by the end, the time integral of its force (N s)."""
        self._need_wall()
        assert self.impulse is not None
        return float(self.impulse[-1])

    def wall_dissipated(self) -> float:
        """Energy dissipated at the wall by the end (J)."""
        self._need_wall()
        return float(self.dissipated()[-1])

    def momentum(self) -> FloatArray:
        """Total momentum of the beads (the striker counted) at every step (N s)."""
        return (self.v * self.model.masses).sum(axis=1)

    def reached(self) -> NDArray[np.bool_]:
        """Contacts the wave reached: peak force above 1e-6 of the largest (as
        :meth:`granwave.chain.results.ChainResult.reached`)."""
        peak = self.peak_forces()
        return peak > 1e-6 * peak.max()

    def alpha_at(self, k: int, t: float) -> float:
        """Overlap of contact ``k`` at time ``t`` (quintic Hermite between steps)."""
        j = int(np.searchsorted(self.t, t, side="right"))
        j = min(max(j, 1), self.t.size - 1)
        t0, t1 = self.t[j - 1], self.t[j]
        h = t1 - t0
        return float(_hermite5((t - t0) / h, h, self.alpha[j - 1, k], self.alpha_dot[j - 1, k],
                               self.alpha_ddot[j - 1, k], self.alpha[j, k],
                               self.alpha_dot[j, k], self.alpha_ddot[j, k]))

    def forces_at(self, times: ArrayLike) -> FloatArray:
        """Force of every contact at the given times (N), shape (len(times), n_beads - 1).

        Overlaps are interpolated; ``alpha_max`` is taken as the larger of its value at the
        step before and the interpolated overlap (exact unless a contact turns inside a step).
        """
        ts = np.atleast_1d(np.asarray(times, dtype=float))
        j = np.clip(np.searchsorted(self.t, ts, side="right"), 1, self.t.size - 1)
        t0, t1 = self.t[j - 1], self.t[j]
        h = (t1 - t0)[:, None]
        s = ((ts - t0) / (t1 - t0))[:, None]
        a = _hermite5(s, h, self.alpha[j - 1], self.alpha_dot[j - 1], self.alpha_ddot[j - 1],
                      self.alpha[j], self.alpha_dot[j], self.alpha_ddot[j])
        am = np.maximum(self.alpha_max[j - 1], a)
        f, _ = self.model.force(np.ravel(a), np.ravel(am))
        return f.reshape(a.shape)

    def arrival_times(self, fraction: float = 0.01) -> FloatArray:
        """Time at which the leading front reaches each contact (s; NaN if it never did).

        The first time the force exceeds ``fraction`` of the contact's peak force
        (the definition of :meth:`granwave.chain.ChainResult.arrival_times`).
        """
        if not 0 < fraction < 1:
            raise ValueError(f"fraction must be in (0, 1), got {fraction}")
        peak = self.peak_forces()
        reached = self.reached()
        out = np.full(peak.size, np.nan)
        for k in np.nonzero(reached)[0]:
            out[k] = self._crossing(int(k), fraction * peak[k])
        return out

    def _crossing(self, k: int, level: float) -> float:
        m = self.model
        am_end = float(self.alpha_max[-1, k])
        # the overlap of `level` on the loading curve (increasing up to any force jump)
        a_level = brentq(lambda a: float(m.loading_force(k, a)[0]) - level, 0.0, am_end,
                         xtol=1e-15 * am_end, rtol=4 * np.finfo(float).eps)
        above = np.nonzero(self.alpha[:, k] >= a_level)[0]
        j = int(above[0])
        if j == 0:
            return float(self.t[0])
        t0, t1 = self.t[j - 1], self.t[j]
        h = t1 - t0
        args = (h, self.alpha[j - 1, k], self.alpha_dot[j - 1, k], self.alpha_ddot[j - 1, k],
                self.alpha[j, k], self.alpha_dot[j, k], self.alpha_ddot[j, k])
        # first sign change on a fine grid of the step, then a root in that cell
        s = np.linspace(0.0, 1.0, 65)
        g = np.asarray(_hermite5(s, *args)) - a_level
        i = int(np.nonzero(g >= 0)[0][0])
        if i == 0:
            return float(t0)
        root = brentq(lambda x: float(_hermite5(x, *args)) - a_level, s[i - 1], s[i],
                      xtol=1e-15, rtol=4 * np.finfo(float).eps)
        return float(t0 + root * h)

    def dissipated(self) -> FloatArray:
        """Energy dissipated in each contact by the end (J)."""
        return self.model.dissipation(self.alpha_max[-1])

    def energies(self, every: int = 1) -> dict[str, FloatArray]:
        """Energy budget at every ``every``-th step and at the last one.

        Returns
        -------
        dict
            ``t``, ``kinetic``, ``elastic``, ``dissipated``, ``work`` and
            ``balance`` = kinetic + elastic + dissipated - work (J), as ``v_balance`` of
            ``inputs/chain.in``. The work is the pulse's, plus the initial kinetic energy when
            beads start moving (``v0``: a striker's, as ``inputs/chain.in`` counts it).
            Elastic and dissipated energies include the wall's contact, which a chain with a
            wall also gives alone as ``wall_elastic`` and ``wall_dissipated``. For rows
            (:class:`RowGeometry`), per bead of a row: ``z`` contacts each, the work on one bead
            of row 0.
        """
        idx = np.unique(np.r_[np.arange(0, self.t.size, max(1, every)), self.t.size - 1])
        m = self.model
        ke = 0.5 * (self.v[idx] ** 2 * m.masses).sum(axis=1)
        pe = np.empty(idx.size)
        dis = np.empty(idx.size)
        pe_wall = np.zeros(idx.size)
        dis_wall = np.zeros(idx.size)
        for row, j in enumerate(idx):
            _, u = m.force(self.alpha[j], self.alpha_max[j])
            d = m.dissipation(self.alpha_max[j])
            pe[row] = u.sum() * m.contacts_per_bead
            dis[row] = d.sum() * m.contacts_per_bead
            if m.wall:
                pe_wall[row], dis_wall[row] = u[-1], d[-1]
        work = self.work[idx]
        if m.v0 is not None:
            work = work + 0.5 * float(np.sum(m.masses * m.v0**2))
        out = {"t": self.t[idx], "kinetic": ke, "elastic": pe, "dissipated": dis, "work": work,
               "balance": ke + pe + dis - work}
        if m.wall:
            out.update(wall_elastic=pe_wall, wall_dissipated=dis_wall)
        return out

    def energy_closure(self, every: int = 1) -> float:
        """Largest |balance| relative to the final work (as ``ChainResult.energy_closure``;
        for a striker, relative to its initial kinetic energy)."""
        e = self.energies(every)
        return float(np.max(np.abs(e["balance"])) / e["work"][-1])


def _rate(t: float, k: int, dense: Callable[[float], FloatArray], nc: int, n: int) -> float:
    """alpha' of contact k at time t on a step's dense output (state: alpha, v, W[, J]); the
    wall's contact (k = n - 1) closes at the last bead's speed."""
    y = dense(t)
    return float(y[nc + k] - (y[nc + k + 1] if k + 1 < n else 0.0))


def _rates(y: FloatArray, nc: int, n: int, wall: bool) -> FloatArray:
    """alpha' of every contact in state ``y`` (the wall's last, with ``wall``)."""
    rate = y[nc:nc + n - 1] - y[nc + 1:nc + n]
    return np.append(rate, y[nc + n - 1]) if wall else rate


def solve_chain(model: ChainModel, t_end: float, rtol: float = DEFAULT_RTOL,
                atol: float | None = None) -> ReferenceResult:
    """Integrate the chain from rest (or ``model.v0``) to ``t_end``.

    Parameters
    ----------
    model : ChainModel
        The chain.
    t_end : float
        End time (s).
    rtol : float
        Relative tolerance of DOP853.
    atol : float, optional
        Absolute tolerance in units of each component's scale (overlaps: alpha_y of the
        smallest contact, or 1e-4 R* for hertz; speeds: I/m_1 or max |v0|; work: I^2/m_1 or
        the initial kinetic energy; a wall's impulse: I or the largest initial momentum).
        Defaults to ``rtol``.

    Returns
    -------
    ReferenceResult
    """
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0, got {t_end}")
    n = model.n_beads
    nc = model.n_contacts
    has_wall = model.wall
    m = model.masses
    a_scale = model.alpha_scale()
    impulse = 2.0 * abs(model.P) * model.T / math.pi
    v0 = np.zeros(n) if model.v0 is None else model.v0
    v_scale = max(impulse / m[0], float(np.max(np.abs(v0))))
    w_scale = max(impulse**2 / m[0], float(0.5 * np.sum(m * v0**2)), 1e-300)
    scales = [np.full(nc, a_scale), np.full(n, v_scale), [w_scale]]
    if has_wall:               # the wall's impulse J, J' = F_wall
        scales.append([max(impulse, float(np.max(np.abs(m * v0))), 1e-300)])
    atol_vec = (rtol if atol is None else atol) * np.concatenate(scales)
    sl_a, sl_v = slice(0, nc), slice(nc, nc + n)
    i_work = nc + n
    # memory: a contact is loading (alpha_max = alpha) or on the branch of alpha_max[k]
    # (kept on the state: the overlap, or the approach of rows, which turns with it)
    loading = np.ones(nc, dtype=bool)
    alpha_max = np.zeros(nc)
    margin = _TURN_MARGIN * a_scale
    touch = model.touch_state()
    evaluations = 0

    def rhs_for(pulse_on: bool) -> Callable[[float, FloatArray], FloatArray]:
        amp, dur = model.P, model.T

        def rhs(t: float, y: FloatArray) -> FloatArray:
            nonlocal evaluations
            evaluations += 1
            x, v = y[sl_a], y[sl_v]
            f, _ = model.force(model.overlap(x), model.overlap(np.where(loading, x, alpha_max)))
            f = model.axial_force(x, f)
            push = amp * math.sin(math.pi * t / dur) if pulse_on else 0.0
            out = np.empty_like(y)
            acc = out[sl_v]
            acc[:] = 0.0
            if has_wall:       # contact n - 1 pushes the last bead back, and the wall
                out[sl_a] = np.append(v[:-1] - v[1:], v[-1])
                acc -= f
                acc[1:] += f[:-1]
                out[i_work + 1] = f[-1]
            else:
                out[sl_a] = v[:-1] - v[1:]
                acc[:-1] -= f
                acc[1:] += f
            acc[0] += push
            acc /= m
            out[i_work] = push * v[0]
            return out

        return rhs

    def memory() -> FloatArray:
        return np.maximum(model.overlap(np.where(loading, ys[-1][sl_a], alpha_max)), 0.0)

    def climb(y: FloatArray) -> None:
        # contacts back above their alpha_max are on the loading curve again (the law's
        # max(alpha, alpha_max) already gave them the loading force)
        up = ~loading & (y[sl_a] > alpha_max)
        loading[up] = True

    y = np.concatenate([np.broadcast_to(model.rest_state(), (nc,)), v0,
                        [0.0, 0.0] if has_wall else [0.0]])
    pulse_on = model.P != 0.0
    ts: list[float] = [0.0]
    ys: list[FloatArray] = [y]
    fs: list[FloatArray] = [rhs_for(pulse_on)(0.0, y)]
    ams: list[FloatArray] = [memory()]
    t = 0.0
    h_next: float | None = None
    events = 0
    start = time.perf_counter()
    while t < t_end:
        on = pulse_on and t < model.T
        bound = min(model.T, t_end) if on else t_end
        fun = rhs_for(on)
        first = None if h_next is None else min(h_next, bound - t)
        solver = DOP853(fun, t, ys[-1], bound, rtol=rtol, atol=atol_vec, first_step=first)
        fs[-1] = solver.f
        event = False
        while solver.status == "running":
            solver.step()
            if solver.status == "failed":
                raise RuntimeError(f"DOP853 failed at t = {solver.t}")
            t0, t1 = float(solver.t_old), float(solver.t)
            y0, y1 = solver.y_old, solver.y
            rate0 = _rates(y0, nc, n, has_wall)
            rate1 = _rates(y1, nc, n, has_wall)
            turning = np.nonzero((rate0 >= 0.0) & (rate1 < 0.0))[0]
            first_turn: tuple[float, int] | None = None
            if turning.size:
                dense = solver.dense_output()
                for k in turning:
                    k = int(k)
                    tk = t0 if _rate(t0, k, dense, nc, n) <= 0.0 else brentq(
                        _rate, t0, t1, args=(k, dense, nc, n), xtol=1e-16 * t1,
                        rtol=4 * np.finfo(float).eps)
                    top = float(dense(tk)[k])
                    # a turn matters where alpha is a new maximum (> 0 and above the
                    # remembered one, beyond a rounding margin)
                    ref = (max(touch, float(y0[k])) if loading[k]
                           else float(alpha_max[k]))
                    if top > ref + margin and (first_turn is None or tk < first_turn[0]):
                        first_turn = (tk, k)
            if first_turn is not None:
                tk, k = first_turn
                yk = np.asarray(dense(tk))
                climb(yk)
                loading[k] = False
                alpha_max[k] = yk[k]
                events += 1
                h_next = max(tk - t0, 1e-3 * (t1 - t0))
                t = tk
                ts.append(t)
                ys.append(yk)
                fs.append(fun(t, yk))    # replaced by the new solver's derivative
                ams.append(memory())
                event = True
                break
            climb(y1)
            ts.append(t1)
            ys.append(y1.copy())
            fs.append(np.asarray(solver.f).copy())
            ams.append(memory())
            h_next = t1 - t0
        if not event:
            t = bound
    wall = time.perf_counter() - start
    # f is continuous at T (the pulse ends at zero force), so one derivative serves both pieces
    t_arr = np.asarray(ts)
    y_arr = np.asarray(ys)
    f_arr = np.asarray(fs)
    acc = f_arr[:, sl_v]
    if has_wall:               # the wall does not move
        acc = np.column_stack([acc, np.zeros(acc.shape[0])])
    x, x_dot, x_ddot = y_arr[:, sl_a], f_arr[:, sl_a], acc[:, :-1] - acc[:, 1:]
    if model.geometry is None:
        alpha, alpha_dot, alpha_ddot = x, x_dot, x_ddot
    else:                      # from the approach to the overlap, alpha(Delta)
        g = model.geometry
        slope = g.slope(x)
        alpha = g.overlap(x)
        alpha_dot = slope * x_dot
        alpha_ddot = g.curvature(x) * x_dot**2 + slope * x_ddot
    return ReferenceResult(
        model=model, t=t_arr, alpha=alpha, alpha_dot=alpha_dot, alpha_ddot=alpha_ddot,
        alpha_max=np.asarray(ams), v=y_arr[:, sl_v], work=y_arr[:, i_work], rtol=rtol,
        evaluations=evaluations, wall=wall, events=events,
        impulse=y_arr[:, i_work + 1] if has_wall else None,
    )


def solve_scene(scene: ChainScene, t_end: float | None = None, rtol: float = DEFAULT_RTOL,
                atol: float | None = None) -> ReferenceResult:
    """Reference solution of a :class:`~granwave.chain.ChainScene` (its ``dt`` is ignored).

    Parameters
    ----------
    scene : ChainScene
        The chain, material, law and pulse.
    t_end : float, optional
        End time (s); defaults to ``scene.t_end``.
    rtol, atol : float
        Tolerances, as in :func:`solve_chain`.
    """
    return solve_chain(ChainModel.from_scene(scene), scene.t_end if t_end is None else t_end,
                       rtol=rtol, atol=atol)


# comparing LAMMPS with the reference


def crossing_time(times: FloatArray, values: FloatArray, level: float) -> float:
    """First time a sampled series reaches ``level``, by cubic interpolation (s; NaN if never).

    The cubic through the four samples around the first sample at or above ``level`` (the
    two on either side, shifted inwards at the ends) is solved for ``level`` in the bracketing
    interval.
    """
    above = np.nonzero(values >= level)[0]
    if above.size == 0:
        return math.nan
    j = int(above[0])
    if j == 0:
        return float(times[0])
    lo = min(max(j - 2, 0), max(times.size - 4, 0))
    idx = np.arange(lo, min(lo + 4, times.size))
    x0, x1 = times[j - 1], times[j]
    scale = x1 - x0
    coef = np.polyfit((times[idx] - x0) / scale, values[idx] - level, idx.size - 1)
    roots = np.roots(coef)
    real = roots[np.abs(roots.imag) < 1e-9].real
    inside = real[(real >= -1e-9) & (real <= 1 + 1e-9)]
    if inside.size == 0:       # the straight line, as ChainResult.arrival_times
        f0, f1 = values[j - 1], values[j]
        return float(x0 + (level - f0) / (f1 - f0) * scale)
    return float(x0 + inside.min() * scale)

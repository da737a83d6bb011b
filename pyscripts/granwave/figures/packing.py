"""Figures of packing runs: the contact network by peak force, the dissipation map, peak force
and front position by direction, the energy balance, and (from per-atom dumps) wave snapshots
and an animated GIF.

:func:`write_figures` writes the whole set of one run into a directory (what ``granwave
packing`` and ``granwave demo`` call); each other function draws one figure and returns its path.
Lengths are drawn in bead diameters d, from the packing's lower left bead.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import LogNorm
from numpy.typing import NDArray

from granwave.figures import common
from granwave.figures.common import save
from granwave.figures.traces import wall_force
from granwave.packing.analysis import (
    ContactMap,
    EnergyBalance,
    by_direction,
    contact_map,
    energy_balance,
    front_speeds,
)
from granwave.packing.results import PackingResult

# the directions drawn (a +y load is mirror-symmetric about 90 in a symmetric packing)
SHOWN = (0.0, 30.0, 60.0, 90.0)
# per-atom fields: a bead moves when faster than this fraction of the load's speed scale
MOVING_FRACTION = 1e-3
GIF_FRAMES = 40


def _network(ax: plt.Axes, cmap: ContactMap, values: NDArray[np.float64], label: str,
             scale: float, unit: str) -> None:
    """Contacts as segments between bead centres, coloured by ``values`` (log scale); contacts
    with no positive value in light grey."""
    d, x0, y0 = cmap.diameter, min(cmap.x1.min(), cmap.x2.min()), min(cmap.y1.min(),
                                                                        cmap.y2.min())
    seg = np.stack([np.column_stack([cmap.x1, cmap.y1]), np.column_stack([cmap.x2, cmap.y2])],
                   axis=1)
    seg = (seg - np.array([x0, y0])) / d
    shown = np.isfinite(values) & (values > 0)
    ax.add_collection(LineCollection(seg[~shown], colors="0.85", linewidths=0.5))
    if shown.any():
        v = values[shown] / scale
        top = float(v.max())
        lines = LineCollection(seg[shown], array=v, cmap="inferno_r", linewidths=1.5,
                               norm=LogNorm(vmin=max(float(v.min()), 1e-4 * top), vmax=top))
        ax.add_collection(lines)
        plt.colorbar(lines, ax=ax, label=f"{label} ({unit})", shrink=0.8)
    ax.plot((cmap.impact.x - x0) / d, (cmap.impact.y - y0) / d, "v", color="tab:blue", ms=7)
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set(xlabel="x / d", ylabel="y / d")


def contact_network(cmap: ContactMap, path: Path) -> Path:
    """The contacts coloured by their peak force, log scale (the triangle marks the impact)."""
    fig, ax = plt.subplots(figsize=(7, 6))
    peak = np.where(cmap.reached, cmap.peak, np.nan)
    _network(ax, cmap, peak, "peak force", 1e3, "kN")
    ax.set_title("Contact network by peak force")
    return save(fig, path)


def dissipation_map(cmap: ContactMap, path: Path) -> Path:
    """The energy dissipated in each contact, log scale (grey: none)."""
    fig, ax = plt.subplots(figsize=(7, 6))
    _network(ax, cmap, cmap.dissipated, "dissipated", 1e-3, "mJ")
    total = float(np.nansum(cmap.dissipated))
    ax.set_title(f"Dissipation per contact (total {total:.3g} J)")
    return save(fig, path)


def peak_force_by_direction(cmap: ContactMap, path: Path,
                            directions: Sequence[float] = SHOWN) -> Path:
    """Peak force against distance from the impact, one series per angle bin."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for centre, sub in by_direction(cmap, directions).items():
        order = np.argsort(sub.distance)
        ax.semilogy(sub.distance[order] / cmap.diameter, sub.peak[order] / 1e3, "o", ms=3,
                    label=f"{centre:g} deg")
    ax.set(xlabel="distance from the impact / d", ylabel="peak force (kN)",
           title="Peak force by direction (bins of +-15 deg)")
    ax.legend(fontsize=8)
    return save(fig, path)


def front_by_direction(cmap: ContactMap, t_end: float, path: Path,
                       directions: Sequence[float] = SHOWN,
                       atom_time: NDArray[np.float64] | None = None,
                       atom_front: NDArray[np.float64] | None = None,
                       atom_directions: Sequence[float] | None = None) -> Path:
    """Front position against time by direction: each contact's distance at its arrival time
    (points) with the fitted front speed (dashed, :func:`~granwave.packing.analysis.
    front_speeds`), and the farthest moving bead from the per-atom dump (lines) if given."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    colours = {}
    fronts = {f.direction: f for f in front_speeds(cmap, t_end, directions)}
    for centre, sub in by_direction(cmap, directions).items():
        ok = np.isfinite(sub.arrival)
        f = fronts[centre]
        pts = ax.plot(sub.arrival[ok] * 1e6, sub.distance[ok] / cmap.diameter, "o", ms=2.5,
                      label=f"{centre:g} deg: {f.speed:.0f} m/s")
        colours[centre] = pts[0].get_color()
        if np.isfinite(f.speed):
            t = np.array([0.0, float(np.nanmax(sub.arrival[ok]))])
            ax.plot(t * 1e6, (f.intercept + f.speed * t) / cmap.diameter, "--", lw=0.8,
                    color=colours[centre])
    if atom_time is not None and atom_front is not None and atom_directions is not None:
        for k, centre in enumerate(atom_directions):
            if centre in colours:
                ax.plot(atom_time * 1e6, atom_front[:, k] / cmap.diameter, "-", lw=1,
                        color=colours[centre], label=f"{centre:g} deg, moving beads")
    ax.set(xlabel="time (us)", ylabel="front distance from the impact / d",
           title="Wave front by direction")
    ax.legend(fontsize=7)
    return save(fig, path)


def energy_budget(e: EnergyBalance, path: Path) -> Path:
    """Kinetic, elastic and dissipated energy, the work of the load and their balance."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    t = e.time * 1e6
    lines = [(e.kinetic, "kinetic"), (e.potential, "elastic (pe)"),
             (e.dissipated, "dissipated"), (e.work, "work of the load")]
    total, what = e.kinetic + e.potential + e.dissipated, "kinetic + pe + dissipated"
    if np.any(e.wall != 0.0):
        lines.append((e.wall, "at the wall (stored + dissipated)"))
        total, what = total + e.wall, what + " + wall"
    for values, label in [*lines, (total, what)]:
        ax.plot(t, values, "--" if label == what else "-", label=label)
    ax.set(xlabel="time (us)", ylabel="energy (J)",
           title=f"Energy balance (closure {e.closure:.1e} of the work)")
    ax.legend(fontsize=8)
    return save(fig, path)


def _beads(ax: plt.Axes, x: NDArray, y: NDArray, r: NDArray, speed: NDArray, norm: LogNorm,
           origin: tuple[float, float], d: float) -> EllipseCollection:
    """Beads as circles of their true size, coloured by speed."""
    xy = np.column_stack([(x - origin[0]) / d, (y - origin[1]) / d])
    beads = EllipseCollection(2 * r / d, 2 * r / d, 0.0, units="xy", offsets=xy,
                              offset_transform=ax.transData, cmap="magma", norm=norm,
                              edgecolors="none")
    beads.set_array(np.clip(speed, norm.vmin, None))
    ax.add_collection(beads)
    ax.set_xlim(xy[:, 0].min() - 1, xy[:, 0].max() + 1)
    ax.set_ylim(xy[:, 1].min() - 1, xy[:, 1].max() + 1)
    ax.set_aspect("equal")
    return beads


def wave_snapshots(snaps: dict[str, NDArray], path: Path, threshold: float, d: float) -> Path:
    """Beads coloured by speed (log scale from ``threshold``) at the snapshots' times."""
    n = snaps["time"].size
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 3.8), squeeze=False)
    norm = LogNorm(vmin=threshold, vmax=max(float(snaps["speed"].max()), 10 * threshold))
    origin = (float(snaps["x"][0].min()), float(snaps["y"][0].min()))
    for k, ax in enumerate(axes[0]):
        beads = _beads(ax, snaps["x"][k], snaps["y"][k], snaps["radius"][k], snaps["speed"][k],
                       norm, origin, d)
        ax.set(title=f"t = {snaps['time'][k] * 1e6:.0f} us", xlabel="x / d")
    axes[0][0].set_ylabel("y / d")
    fig.colorbar(beads, ax=list(axes[0]), label="speed (m/s)", shrink=0.8)
    return save(fig, path)


def wave_gif(snaps: dict[str, NDArray], path: Path, threshold: float, d: float,
             fps: int = 8) -> Path | None:
    """An animated GIF of the beads coloured by speed; None (nothing written) without Pillow."""
    try:
        import PIL  # noqa: F401, PLC0415 (PillowWriter needs it)
        from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: PLC0415
    except ImportError:
        return None
    fig, ax = plt.subplots(figsize=(5, 5))
    norm = LogNorm(vmin=threshold, vmax=max(float(snaps["speed"].max()), 10 * threshold))
    origin = (float(snaps["x"][0].min()), float(snaps["y"][0].min()))
    beads = _beads(ax, snaps["x"][0], snaps["y"][0], snaps["radius"][0], snaps["speed"][0],
                   norm, origin, d)
    fig.colorbar(beads, ax=ax, label="speed (m/s)", shrink=0.8)
    ax.set(xlabel="x / d", ylabel="y / d")

    def draw(k: int) -> list:
        beads.set_offsets(np.column_stack([(snaps["x"][k] - origin[0]) / d,
                                           (snaps["y"][k] - origin[1]) / d]))
        beads.set_array(np.clip(snaps["speed"][k], threshold, None))
        ax.set_title(f"bead speed, t = {snaps['time'][k] * 1e6:.0f} us")
        return [beads]

    anim = FuncAnimation(fig, draw, frames=snaps["time"].size, blit=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim.save(path, writer=PillowWriter(fps=fps), dpi=min(common.DPI, 80))
    plt.close(fig)
    return path


def write_figures(result: PackingResult, out: str | Path, atoms_dump: str | Path | None = None,
                  snapshots: int = 4, gif: bool = True) -> list[Path]:
    """Every figure of one run, into ``out``.

    Always: ``contact_network.png``, ``dissipation_map.png``, ``peak_force.png``,
    ``front.png``, ``energy.png``; with a wall ``wall_force.png``. With a per-atom dump
    (``atoms_dump``, e.g. ``lammps/atoms.dump`` of a run with ``atoms_every`` > 0) also
    ``snapshots.png`` (``snapshots`` times) and, with
    Pillow installed and ``gif``, ``wave.gif``; the front figure then also shows the farthest
    moving bead by direction. Without a contact between beads that carried force (e.g. a
    striker on two beads that part), only ``energy.png``, with a warning.
    """
    out, scene = Path(out), result.scene
    cmap = contact_map(result)
    if len(cmap) == 0:
        warnings.warn("no contact between beads of the packing carried force (a striker's own "
                      "contacts have no place in it): only energy.png is drawn", stacklevel=2)
        return [energy_budget(energy_balance(result), out / "energy.png")]
    written = [contact_network(cmap, out / "contact_network.png"),
               dissipation_map(cmap, out / "dissipation_map.png"),
               peak_force_by_direction(cmap, out / "peak_force.png"),
               energy_budget(energy_balance(result), out / "energy.png")]
    if result.wall is not None:
        written.append(wall_force(result.wall, out / "wall_force.png"))
    if atoms_dump is None or not Path(atoms_dump).is_file():
        written.append(front_by_direction(cmap, scene.t_end, out / "front.png"))
        return written
    from granwave.packing.atoms import (  # noqa: PLC0415 (MDAnalysis is slow to import)
        AtomFields,
        Snapshots,
        evenly,
        open_atoms,
        reference_speed,
    )

    assert scene.dt is not None
    universe = open_atoms(atoms_dump, scene.dt)
    mass = float(scene.material.bead_mass(scene.radius))
    threshold = MOVING_FRACTION * reference_speed(scene.P, scene.T, scene.v, mass)
    fields = AtomFields(universe, scene.material.rho, scene.dt, cmap.impact, threshold,
                        directions=SHOWN).run()
    written.append(front_by_direction(cmap, scene.t_end, out / "front.png",
                                      atom_time=fields.results.time,
                                      atom_front=fields.results.front, atom_directions=SHOWN))
    n = universe.trajectory.n_frames
    shots = Snapshots(universe, scene.dt).run(frames=evenly(n, snapshots + 1)[1:] or [0])
    written.append(wave_snapshots(shots.results, out / "snapshots.png", threshold,
                                  cmap.diameter))
    if gif:
        movie = Snapshots(universe, scene.dt).run(frames=evenly(n, GIF_FRAMES))
        made = wave_gif(movie.results, out / "wave.gif", threshold, cmap.diameter)
        if made is not None:
            written.append(made)
    return written

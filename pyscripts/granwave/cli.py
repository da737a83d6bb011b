"""The ``granwave`` command: run chains and sweeps, reproduce the paper, plot stored runs.

Examples
--------
::

    granwave chain --P 20e3 --T 10e-6 --beads 100 --out out/chain     # one chain, summary.json
    granwave sweep --dir out/sweep --beads 450 --t-end 8e-3            # the paper's Table 1
    granwave sweep --dir out/sweep --list                              # what is stored
    granwave reproduce --out out/reproduce                             # laws.json, report.md
    granwave reproduce --quick --out /tmp/quick                        # small version, seconds
    granwave plot out/sweep --out out/plots                            # figures of stored runs
    granwave materials                                                 # the named materials
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from granwave import __version__

_DESCRIPTION = """\
Stress waves in elasto-plastic bead chains (LAMMPS pair style gran/ep) and the reproduction of
Pal, Awasthi & Geubelle, Granular Matter 15 (2013) 747, Sect. 3."""

_EPILOG = """\
examples:
  granwave demo --out out/demo                                    elastic vs plastic chain, figures
  granwave chain --P 20e3 --T 10e-6 --beads 100 --out out/chain   one chain, OUT/summary.json
  granwave sweep --dir out/sweep --beads 450 --t-end 8e-3          the paper's Table 1 loads
  granwave sweep --dir out/sweep --list                            what a sweep holds
  granwave reproduce --out out/reproduce                           laws.json, report.md, figures
  granwave reproduce --quick --out /tmp/quick                      the same, small, in seconds
  granwave plot out/sweep --out out/plots                          figures of stored runs
  granwave materials                                               the named bead materials
  granwave chain --material chrome_steel_52100 --radius 3e-3 --out out/steel
                                                                   a chain of 6 mm steel beads
  granwave packing --lattice hex --across 21 --rows 21 --load bead --t-end 100e-6 --out out/p
                                                                   a 2-D packing hit on one bead

Every command has its own --help. Units are SI (N, s, m). Chains are by default of the paper's
brass beads (R = 4.7625 mm, E = 115 GPa, nu = 0.3, sigma_y = 550 MPa, rho = 8500 kg/m^3; chain
and packing take --material and --radius), just touching, hit on bead 1 by the half-sine force
P sin(pi t / T) of impulse I = 2 P T / pi."""


class _Formatter(argparse.HelpFormatter):
    """Wrapped text; defaults shown where they mean something."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (action.default not in (None, False, argparse.SUPPRESS) and "%(default)" not in text
                and action.option_strings):
            text += " (default: %(default)s)"
        return text


# granwave chain's output directory by default
CHAIN_OUT = Path("out/chain")


class UsageError(Exception):
    """Bad input found after parsing (exit status 2, like argparse's own errors)."""


class _Recorded(argparse.Action):
    """Store the value and record that the option was given (``args.given``), for options
    that another one replaces (``--beads-file`` replaces ``--beads``, ``--radius``, ...)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        setattr(namespace, self.dest, values)
        namespace.given = [*getattr(namespace, "given", []), self.option_strings[0]]


# what --beads-file replaces: the count, radius and material of uniform beads
BEADS_FILE_REPLACES = ("--beads", "--radius", "--material", "--E", "--nu", "--sigma-y",
                       "--density")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def _positive_float(text: str) -> float:
    value = _number(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text}")
    return value


def _finite_positive(text: str) -> float:
    value = _number(text)
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text}")
    return value


def _poisson(text: str) -> float:
    value = _number(text)
    if not -1.0 < value < 0.5:
        raise argparse.ArgumentTypeError(f"Poisson's ratio must be in (-1, 0.5), got {text}")
    return value


def _material_name(text: str) -> str:
    from granwave.core.material import material  # noqa: PLC0415

    try:
        material(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _add_material_options(p: argparse.ArgumentParser) -> None:
    """--material NAME, the four properties that override its values, and --radius (fixed
    interface of issue 13, shared by chain and packing)."""
    from granwave.core.material import DEFAULT_MATERIAL, DEFAULT_RADIUS  # noqa: PLC0415

    g = p.add_argument_group("beads", "the beads' material (granwave materials lists the names; "
                             "docs/materials.md the sources) and radius; --E, --nu, --sigma-y "
                             "and --density override that property of the named material")
    g.add_argument("--material", metavar="NAME", type=_material_name, default=DEFAULT_MATERIAL,
                   action=_Recorded, help="bead material")
    g.add_argument("--E", metavar="PA", type=_finite_positive, default=None, action=_Recorded,
                   help="Young's modulus (Pa)")
    g.add_argument("--nu", metavar="X", type=_poisson, default=None, action=_Recorded,
                   help="Poisson's ratio")
    g.add_argument("--sigma-y", metavar="PA", type=_finite_positive, default=None,
                   action=_Recorded, help="yield strength (Pa)")
    g.add_argument("--density", metavar="KG/M3", type=_finite_positive, default=None,
                   action=_Recorded, help="density (kg/m^3)")
    g.add_argument("--radius", metavar="M", type=_finite_positive, default=DEFAULT_RADIUS,
                   action=_Recorded, help="bead radius (m; a random packing's mean radius)")


def _add_striker_body(g: Any, default_radius: str) -> None:
    """--striker-radius and --striker-material, the same for chain and packing strikers."""
    g.add_argument("--striker-radius", metavar="M", type=_finite_positive, default=None,
                   help=f"striker radius (m); default: {default_radius}")
    g.add_argument("--striker-material", metavar="NAME", type=_material_name, default=None,
                   help="striker material (granwave materials lists the names); default: "
                        "the beads' material, with --E, --nu, --sigma-y and --density")


def _add_striker_options(p: argparse.ArgumentParser) -> None:
    """granwave chain's --load and its striker (fixed interface of issue 13)."""
    g = p.add_argument_group("striker", "--load striker: one more bead (atom N+1), just "
                             "touching bead 1, moving at --v along +x, instead of the pulse")
    g.add_argument("--load", choices=("pulse", "striker"), default="pulse",
                   help="the half-sine pulse (--P or --impulse, --T) on bead 1, or a striker")
    g.add_argument("--v", metavar="M/S", type=_finite_positive, default=None,
                   help="striker speed (m/s); needed with --load striker")
    _add_striker_body(g, "the beads' --radius")


def _striker_body(args: argparse.Namespace, also: dict[str, Any] | None = None
                  ) -> dict[str, Any]:
    """The scene's striker_radius and striker_material from --striker-radius and
    --striker-material; with a load other than a striker these (and the options ``also``,
    by flag) are refused by name."""
    from granwave.core.material import material  # noqa: PLC0415

    given = [name for name, value in {**(also or {}), "--striker-radius": args.striker_radius,
                                      "--striker-material": args.striker_material}.items()
             if value is not None]
    if given and args.load != "striker":
        raise UsageError(f"{', '.join(given)} given with --load {args.load}: they describe a "
                         "striker (--load striker)")
    return {"striker_radius": args.striker_radius,
            "striker_material": None if args.striker_material is None
            else material(args.striker_material)}


def _striker(args: argparse.Namespace) -> dict[str, Any]:
    """ChainScene's load fields from --load, --v, --striker-radius and --striker-material, and
    the pulse's from --P, --impulse; options of the other load are refused by name."""
    body = _striker_body(args, {"--v": args.v})
    if args.load == "pulse":
        return {"impulse": args.impulse, "P": None} if args.impulse else {"P": args.P or 20e3}
    if args.v is None:
        raise UsageError("--load striker needs --v M/S, the striker's speed")
    pulse = [name for name, value in (("--P", args.P), ("--impulse", args.impulse))
             if value is not None]
    if pulse:
        raise UsageError(f"{', '.join(pulse)} given with --load striker: a striker takes "
                         "--v, not a pulse")
    return {"load": "striker", "v": args.v, "P": None, **body}


def _bead_material(args: argparse.Namespace) -> Any:
    """The Material of --material with --E, --nu, --sigma-y and --density applied."""
    import dataclasses  # noqa: PLC0415

    from granwave.core.material import material  # noqa: PLC0415

    changes = {field: value for field, value in (("E", args.E), ("nu", args.nu),
                                                 ("sigma_y", args.sigma_y),
                                                 ("rho", args.density)) if value is not None}
    try:
        return dataclasses.replace(material(args.material), **changes)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _contacts(text: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated contact numbers, e.g. 5,20; got {text!r}") from None
    if not values or min(values) < 1:
        raise argparse.ArgumentTypeError(f"contact numbers start at 1, got {text!r}")
    return values


def _sensor_ids(text: str) -> list[int]:
    from granwave.core.sensors import parse_sensor_ids  # noqa: PLC0415

    try:
        return parse_sensor_ids(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _add_sensor_option(p: argparse.ArgumentParser, what: str) -> None:
    """``--sensors ID,ID,...``: OUT/sensors.csv, ``what`` of each sensor bead at every sample."""
    p.add_argument("--sensors", metavar="ID,ID,...", type=_sensor_ids, default=None,
                   help=f"sensor beads (atom IDs): OUT/sensors.csv, {what} at every sample")


def _wall(text: str) -> Any:
    from granwave.core.wall import parse_wall  # noqa: PLC0415

    try:
        return parse_wall(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _add_wall_option(p: argparse.ArgumentParser, where: str) -> None:
    """``--wall none|rigid|NAME`` (fixed interface of issue 13): OUT/wall.csv and the wall's
    entries of summary.json."""
    p.add_argument("--wall", metavar="none|rigid|NAME", type=_wall, default=None,
                   help=f"a flat wall {where}, rigid or of a material (granwave materials "
                        "lists the names): OUT/wall.csv (its force at every sample) and "
                        "wall_peak_force_N, wall_impulse_Ns, wall_dissipated_J in summary.json "
                        "(docs/fix_wall_gran_ep.md)")


def _add_law_options(p: argparse.ArgumentParser) -> None:
    from granwave.core.law import MODELS, PAG_FORMS  # the names' one list, in contact_law.h

    p.add_argument("--model", choices=tuple(MODELS), default="pag", help="contact law")
    p.add_argument("--pag-form", choices=tuple(PAG_FORMS), default="printed",
                   help="PAG law as printed in the paper, or with its defects removed")


def _add_scene_options(p: argparse.ArgumentParser, step: Any = None) -> None:
    """The chain's options; ``step``, if given, is the group that ``--dt`` joins, and ``--dt``
    then has no default (None), so that a ``--dt`` given is never taken for the default."""
    from granwave.core.timestep import DEFAULT_TIMESTEP  # noqa: PLC0415

    p.add_argument("--beads", type=_positive_int, default=100, action=_Recorded,
                   help="beads in the chain")
    _add_law_options(p)
    if step is None:
        p.add_argument("--dt", type=_positive_float, default=DEFAULT_TIMESTEP,
                       help="time step (s)")
    else:
        step.add_argument("--dt", type=_positive_float, default=None,
                          help=f"time step (s); default {DEFAULT_TIMESTEP:g}")
    p.add_argument("--sample-every", type=_positive_int, default=200,
                   help="steps between per-contact force samples")


def _add_dump_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dump", action="store_true",
                   help="also write the per-contact text dump lammps/contacts.dump (OVITO); "
                        "the results are taken in-process without it")


def _add_checkpoint_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--checkpoint-every", metavar="S", type=_positive_float, default=None,
                   help="write a checkpoint (a LAMMPS restart file in OUT/lammps) every S "
                        "seconds of simulated time, from which --resume goes on after a kill")
    p.add_argument("--resume", metavar="DIR", type=Path, default=None,
                   help="go on from the last checkpoint of the killed run whose output "
                        "directory is DIR (run with the same arguments; --out, if given, must "
                        "be DIR); the outputs are those of an uninterrupted run")


def _checkpointing(args: argparse.Namespace, default_out: Path | None = None) -> Any:
    """The --checkpoint-every and --resume of ``args`` (None: neither); a resume writes
    into its directory, and a --out other than it (and than ``default_out``) is an error."""
    from granwave.core.checkpoint import Checkpointing  # noqa: PLC0415

    if args.resume is None:
        return None if args.checkpoint_every is None else Checkpointing(args.checkpoint_every)
    if args.out != args.resume and args.out != default_out:
        raise UsageError(f"--resume {args.resume} goes on in that directory, but --out is "
                         f"{args.out}: give the same directory, or leave --out out")
    if not (args.resume / "lammps").is_dir():
        raise UsageError(f"--resume {args.resume}: no run there (no {args.resume / 'lammps'})")
    args.out = args.resume
    return Checkpointing(args.checkpoint_every, resume=True)


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="granwave", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=_DESCRIPTION, epilog=_EPILOG)
    ap.add_argument("--version", action="version", version=f"granwave {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", required=True)

    # the demo parses its own options (granwave demo --help)
    sub.add_parser("demo", add_help=False,
                   help="an elastic and an elasto-plastic 100-bead chain, with figures")

    p = sub.add_parser("chain", formatter_class=_Formatter, help="run one chain",
                       description="Run one chain hit by a half-sine pulse or a striker and write "
                                   "OUT/summary.json (peak force, dissipation and leading-wave "
                                   "arrival per contact, energy balance), OUT/atoms.csv and "
                                   "OUT/contacts.csv (the packing's columns) and, with --figures, "
                                   "force history, x-t map and peak-force figures.")
    step = p.add_mutually_exclusive_group()
    _add_scene_options(p, step)
    p.add_argument("--adaptive", action="store_true",
                   help="adapt the time step during the run (fix dt/gran_ep) from the stiffest "
                        "contact and the pulse, for a 1e-3 peak-force error; --dt is the "
                        "first step")
    step.add_argument("--target-error", metavar="E", type=_positive_float, default=None,
                      help="take the time step the rule gives for this largest relative "
                           "peak-force error (instead of --dt; docs/accuracy.md)")
    p.add_argument("--calibrate", action="store_true",
                   help="with --target-error: measure the step on this chain by step doubling "
                        "(two or more short pilot runs at coarse steps) instead of taking the "
                        "rule's bound, which is finer than needed on most chains")
    load = p.add_mutually_exclusive_group()
    load.add_argument("--P", type=_positive_float, default=None,
                      help="pulse amplitude (N); default 20e3 unless --impulse is given")
    load.add_argument("--impulse", type=_positive_float, default=None,
                      help="pulse impulse 2 P T / pi (N s), instead of --P")
    p.add_argument("--T", type=_positive_float, default=10e-6, help="pulse duration (s)")
    _add_striker_options(p)
    p.add_argument("--t-end", type=_positive_float, default=400e-6, help="simulated time (s)")
    p.add_argument("--out", type=Path, default=CHAIN_OUT, help="output directory")
    p.add_argument("--figures", action="store_true",
                   help="also write figures (the x-t map shows the first 200 contacts, or up "
                        "to the largest of --contacts)")
    p.add_argument("--contacts", type=_contacts, default="5,10,20",
                   help="contacts (1-based) of the force-history figure")
    _add_sensor_option(p, "the mean of each bead's two contact forces (beads 2..N; "
                          "column bead_ID, N)")
    _add_wall_option(p, "across x just touching bead N")
    _add_checkpoint_options(p)
    _add_dump_option(p)
    _add_material_options(p)
    p.add_argument("--beads-file", metavar="FILE", type=Path, default=None,
                   help="beads of more than one kind: a CSV file with a header and one row "
                        "per bead from bead 1 (the loaded end), columns radius,material or "
                        "radius,E,nu,sigma_y,density (docs/materials.md); it replaces "
                        "--beads, --radius, --material, --E, --nu, --sigma-y and --density")

    p = sub.add_parser("sweep", formatter_class=_Formatter,
                       help="run the paper's Table 1 loads (resumable)",
                       description="Run the ten loads of the paper's Table 1 (impulses 0.127, "
                                   "0.0637 and 0.0127 N s with 2 to 4 amplitudes each) on one "
                                   "chain, storing every finished run in DIR/runs/<key>.npz. "
                                   "Runs already stored are skipped, so an interrupted sweep "
                                   "is resumed by running the same command again.")
    p.add_argument("--dir", type=Path, required=True, help="sweep directory")
    _add_scene_options(p)
    p.add_argument("--t-end", type=_positive_float, default=200e-6, help="simulated time (s)")
    p.add_argument("--printed-impulses", action="store_true",
                   help="use the impulses as printed (0.127, ...) rather than 0.4/pi, ...")
    p.add_argument("--workers", type=_positive_int, default=1,
                   help="LAMMPS processes at once (under mpiexec or srun: the ranks instead, "
                        "N ranks running N-1 LAMMPS at once)")
    p.add_argument("--list", action="store_true",
                   help="only list the runs stored in DIR (key, impulse, amplitude, wall time)")

    p = sub.add_parser("reproduce", formatter_class=_Formatter,
                       help="reproduce the paper's Sect. 3: laws.json, report.md, figures",
                       description="Run (or reuse from the sweep directory) the Table 1 chains "
                                   "and an elastic chain, fit the paper's laws (Eqs. 25-32, "
                                   "velocity scaling) and write OUT/laws.json, OUT/report.md "
                                   "(every constant beside the paper's value) and "
                                   "OUT/figures/*.png (Figs. 2, 7, 11-16). The full version "
                                   "runs 10 chains of 800 beads for 16 ms and one elastic "
                                   "chain (on two cores about 8 minutes at 5 ns, 2.5 minutes "
                                   "with --target-error 1e-3, 1 with --adaptive); --quick "
                                   "runs 5 small chains in seconds. Runs already stored are "
                                   "reused.")
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument("--quick", action="store_true", help="small version (for tests)")
    p.add_argument("--target-error", type=_positive_float, default=None,
                   help="run every chain at the automatic step for this relative peak-force "
                        "error instead of the paper's 5 ns")
    p.add_argument("--adaptive", action="store_true",
                   help="run every chain with the adaptive step (fix dt/gran_ep) for "
                        "--target-error (default 1e-3)")
    p.add_argument("--sweep", type=Path, default=None,
                   help="directory where runs are stored and reused (default OUT/sweep)")
    p.add_argument("--workers", type=_positive_int, default=None,
                   help="LAMMPS processes at once (default 2; under mpiexec or srun: the ranks "
                        "instead, N ranks running N-1 LAMMPS at once)")
    p.add_argument("--dpi", type=_positive_int, default=100, help="resolution of the figures")

    _add_packing_parser(sub)
    sub.add_parser("materials", formatter_class=_Formatter, help="list the named bead materials",
                   description="List the named materials that --material takes, with their "
                               "Young's modulus, Poisson's ratio, yield strength and density; "
                               "docs/materials.md gives the source and condition (temper) of "
                               "every value.")

    p = sub.add_parser("plot", formatter_class=_Formatter, help="figures of stored runs",
                       description="Figures of runs stored in a sweep directory: force "
                                   "histories, x-t force maps and peak force along the chain.")
    p.add_argument("sweep_dir", type=Path, help="sweep directory (from granwave sweep)")
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument("--key", action="append", default=None,
                   help="run key to plot (repeatable; default: every stored run)")
    p.add_argument("--contacts", type=_contacts, default="5,20",
                   help="contacts (1-based) of the force-history figure")
    p.add_argument("--t-max", type=_positive_float, default=1e-3,
                   help="latest time shown in force histories and maps (s)")
    return ap


def _add_packing_parser(sub: Any) -> None:
    """granwave packing: the interface is fixed (scripts outside the project rely on it)."""
    from granwave.core.timestep import DEFAULT_TIMESTEP  # noqa: PLC0415

    p = sub.add_parser(
        "packing", formatter_class=_Formatter, help="run a 2-D packing hit by a pulse or a striker",
        description="Run a planar packing of spheres (hex or square lattice, or a disordered "
                    "packing) hit by a half-sine force on one bead or on row 0, or by a striker "
                    "bead, and write DIR/packing.data, atoms.csv, contacts.csv, summary.json "
                    "and the figures (contact network, dissipation map, peak force and front "
                    "by direction, energy balance; with --atoms-every > 0 also wave snapshots "
                    "and an animated GIF)."
                    " Under 'mpiexec -n N granwave packing ...' one LAMMPS runs across the "
                    "ranks and rank 0 writes the files.")
    p.add_argument("--lattice", choices=("hex", "square", "random"), default=None,
                   help="hex or square lattice (rows along x), or a disordered packing; "
                        "required unless --packing gives it")
    p.add_argument("--across", metavar="NX", type=_positive_int, default=None,
                   help="beads per row (NX); required unless --packing gives it")
    p.add_argument("--rows", metavar="NY", type=_positive_int, default=None,
                   help="rows (NY); required unless --packing gives it")
    p.add_argument("--periodic-across", action="store_true", help="periodic along x")
    p.add_argument("--polydispersity", metavar="S", type=float, default=0.0,
                   help="random: radii uniform in R (1 +- S), S in [0, 1)")
    p.add_argument("--seed", metavar="K", type=_positive_int, default=1,
                   help="random: preparation seed")
    p.add_argument("--preparation", choices=("compress", "deposit", "jam"),
                   default="compress",
                   help="random: compress (inserted, compressed until jammed, released; "
                        "about N^1.5, a minute at 6400 grains), deposit (dropped one by one "
                        "onto a floor, each resting on two others; O(N), seconds at 1e5 "
                        "grains) or jam (started at random, jammed under a falling pressure, "
                        "expanded to touching; as well jammed as compress, minutes at 1e5 "
                        "grains); default compress")
    p.add_argument("--packing", metavar="FILE", type=Path, default=None,
                   help="reuse a stored packing (a packing.data) instead of building one; "
                        "its lattice and counts come from FILE (--lattice, --across and "
                        "--rows, if given, must agree with it)")
    p.add_argument("--load", choices=("row", "bead", "striker"), required=True,
                   help="half-sine force on row 0 or on its middle bead, or a striker bead")
    p.add_argument("--P", metavar="N", type=_positive_float, default=None,
                   help="pulse amplitude (N); default 20e3 for row and bead loads")
    p.add_argument("--T", metavar="S", type=_positive_float, default=None,
                   help="pulse duration (s); default 10e-6 for row and bead loads")
    p.add_argument("--v", metavar="M/S", type=_positive_float, default=None,
                   help="striker speed (m/s)")
    _add_striker_body(p, "the beads' largest radius")
    p.add_argument("--direction", metavar="DEG", type=float, default=90.0,
                   help="bead load: direction of the force, degrees from +x")
    _add_law_options(p)
    step = p.add_mutually_exclusive_group()
    step.add_argument("--dt", metavar="S", type=_positive_float, default=None,
                      help=f"time step (s); default {DEFAULT_TIMESTEP:g}")
    step.add_argument("--target-error", metavar="E", type=_positive_float, default=None,
                      help="largest relative peak-force error wanted; sets the time step")
    p.add_argument("--t-end", metavar="S", type=_positive_float, required=True,
                   help="simulated time (s)")
    p.add_argument("--adaptive", action="store_true",
                   help="adapt the time step during the run (fix dt/gran_ep) from the stiffest "
                        "contact and the pulse, for --target-error (default 1e-3); --dt or "
                        "the rule's step is the first step; needs --atoms-every 0")
    p.add_argument("--calibrate", action="store_true",
                   help="with --target-error: measure the step on this packing by step "
                        "doubling (two or more short serial pilot runs at coarse steps) "
                        "instead of taking the rule's bound")
    p.add_argument("--sample-every", metavar="N", type=_positive_int, default=20,
                   help="steps between per-contact samples")
    p.add_argument("--atoms-every", metavar="N", type=int, default=0,
                   help="steps between per-atom dumps (OVITO, MDAnalysis) and the wave "
                        "snapshots and GIF drawn from them; 0: none")
    p.add_argument("--out", metavar="DIR", type=Path, required=True, help="output directory")
    _add_sensor_option(p, "the net force m a on each bead (columns fx_ID,fy_ID, N)")
    _add_wall_option(p, "along x just touching the top row")
    _add_checkpoint_options(p)
    _add_dump_option(p)
    _add_material_options(p)
    p.add_argument("--materials", metavar="FILE", type=Path, default=None,
                   help="beads of other materials: a CSV file with a header and one row per "
                        "bead, columns id,material or id,E,nu,sigma_y,density (IDs as in "
                        "atoms.csv; docs/packing.md); the other beads keep --material")


def _mpi_world() -> Any:
    """mpi4py's COMM_WORLD when started by mpiexec or srun on more than one rank, else None."""
    import os  # noqa: PLC0415

    size = (os.environ.get("PMI_SIZE") or os.environ.get("OMPI_COMM_WORLD_SIZE")
            or os.environ.get("SLURM_STEP_NUM_TASKS") or "1")
    if int(size) <= 1:
        return None
    try:
        from mpi4py import MPI  # noqa: PLC0415
    except ImportError:
        raise UsageError(f"started on {size} MPI ranks, but mpi4py is not installed "
                         "(pip install mpi4py)") from None
    if MPI.COMM_WORLD.Get_size() == 1:     # e.g. srun without a PMI the mpich wheel speaks
        raise UsageError(f"started as {size} tasks, but MPI sees 1 rank in each: start with "
                         "mpiexec -n N or, under Slurm, srun --mpi=pmi2 -n N")
    return MPI.COMM_WORLD


def _mpi_workers(comm: Any, workers: int | None, default: int) -> int:
    """``--workers`` of sweep and reproduce: ``default`` if not given; under MPI the ranks are
    the workers, so only 1 may be given."""
    if comm is None:
        return default if workers is None else workers
    if workers not in (None, 1):
        raise UsageError(f"--workers {workers} under MPI ({comm.Get_size()} ranks): the ranks "
                         "are the workers (rank 0 hands out the runs, every other rank runs "
                         "one LAMMPS at a time); leave --workers out")
    return 1


def _packing(args: argparse.Namespace) -> int:
    from tqdm import tqdm  # noqa: PLC0415

    from granwave.packing import PackingScene, run_packing  # noqa: PLC0415

    checkpoint = _checkpointing(args)       # before any work: a bad --resume is refused
    comm = _mpi_world()
    missing = [f"--{name}" for name in ("lattice", "across", "rows")
               if getattr(args, name) is None]
    if args.packing is None and missing:
        raise UsageError(f"{', '.join(missing)} needed: the packing is described by "
                         "--lattice, --across and --rows, or read from --packing FILE")
    if args.calibrate and args.target_error is None:
        raise UsageError("--calibrate needs --target-error E (the error to calibrate for)")
    if args.calibrate and (args.adaptive or comm is not None):
        raise UsageError("--calibrate measures a fixed step in serial pilot runs: not with "
                         "--adaptive or under mpiexec (calibrate once serially, then give the "
                         "step it prints as --dt)")
    striker = _striker_body(args)
    try:
        from granwave.core.beads import read_materials  # noqa: PLC0415

        materials = (None if args.materials is None
                     else tuple(read_materials(args.materials).items()))
        scene = PackingScene(
            lattice=args.lattice, across=args.across, rows=args.rows,
            periodic_across=args.periodic_across, polydispersity=args.polydispersity,
            seed=args.seed, preparation=args.preparation,
            packing=None if args.packing is None else str(args.packing),
            load=args.load, P=args.P, T=args.T, v=args.v, direction=args.direction,
            model=args.model, pag_form=args.pag_form, dt=args.dt,
            target_error=args.target_error, t_end=args.t_end, sample_every=args.sample_every,
            atoms_every=args.atoms_every, adaptive=args.adaptive,
            radius=args.radius, material=_bead_material(args), materials=materials,
            wall=args.wall, **striker)
        from granwave.packing.sensors import check_packing_sensors  # noqa: PLC0415

        check_packing_sensors(args.sensors or [], scene.grains)
        if args.calibrate:
            from granwave.packing.calibrate import calibrated_scene  # noqa: PLC0415

            scene = _calibrated("packing", calibrated_scene, scene, args.target_error)
        scene = scene.with_thermo_lines()
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    rank = 0 if comm is None else comm.Get_rank()
    with tqdm(total=scene.steps, desc=f"packing, {scene.grains} grains", unit="step",
              unit_scale=True, disable=None if rank == 0 else True) as bar:
        def advance(done: int, _total: int) -> None:
            bar.update(done - bar.n)

        result = run_packing(scene, args.out, progress=advance, comm=comm,
                             checkpoint=checkpoint, sensors=args.sensors or (), dump=args.dump,
                             say=bar.write)
    if result is None:
        return 0
    s = result.summary()
    print(f"granwave packing: {s['grains']} grains, {s['contacts']} contacts carried force; "
          f"{scene.steps} steps on {s['ranks']} rank(s) in {s['wall_time']:.1f} s; work "
          f"{s['work']:.4g} J, dissipated {s['dissipated']:.4g} J, energy closure "
          f"{s['energy_closure']:.2e}")
    print(f"  wrote {args.out}/packing.data, atoms.csv, contacts.csv, summary.json"
          + (", sensors.csv" if args.sensors else "") + (", wall.csv" if result.wall else ""))
    from granwave.figures.packing import write_figures  # noqa: PLC0415

    dump = args.out / "lammps" / "atoms.dump" if scene.atoms_every > 0 else None
    figures = write_figures(result, args.out, dump)
    if result.sensors is not None:
        from granwave.figures.traces import sensor_traces  # noqa: PLC0415

        figures.append(sensor_traces(result.times, *result.sensors, args.out / "sensors.png"))
    print(f"  wrote the figures: {', '.join(f.name for f in figures)}")
    return 0


def _calibrated(command: str, calibrated_scene: Callable[..., tuple[Any, Any]], scene: Any,
                target_error: float) -> Any:
    """``scene`` at the step its pilot runs measure for ``target_error``, said on stdout; the
    warnings of a coarse step, true of a measured step and not useful, are silenced."""
    from granwave.core.alerts import ignore  # noqa: PLC0415
    from granwave.core.calibrate import PILOT_WARNINGS  # noqa: PLC0415

    scene, calibration = calibrated_scene(scene, target_error, progress=print)
    print(f"granwave {command}: calibrated dt = {calibration.dt:.4g} s for target_error "
          f"{target_error:g} (the rule's bound: {calibration.rule_dt:.4g} s; "
          f"expected error {calibration.expected_error:.2g})")
    ignore(PILOT_WARNINGS)
    return scene


def _chain(args: argparse.Namespace) -> int:
    from granwave.chain import ChainScene, calibrated_scene, run_with_progress
    from granwave.chain.run import WINDOW_CONTACTS
    from granwave.chain.sensors import check_chain_sensors, sensor_columns, sensor_forces
    from granwave.chain.tables import write_tables
    from granwave.core.sensors import write_sensors

    checkpoint = _checkpointing(args, default_out=CHAIN_OUT)  # before any work
    load = _striker(args)
    if args.calibrate and args.target_error is None:
        raise UsageError("--calibrate needs --target-error E (the error to calibrate for)")
    if args.calibrate and args.adaptive:
        raise UsageError("--calibrate measures a fixed step: it cannot be used with --adaptive")
    try:
        scene = ChainScene(model=args.model, pag_form=args.pag_form,
                           dt=args.dt, target_error=None if args.calibrate else args.target_error,
                           t_end=args.t_end, sample_every=args.sample_every, T=args.T,
                           adaptive=args.adaptive, wall=args.wall, **_chain_beads(args),
                           **load)
        if args.calibrate:
            scene = _calibrated("chain", calibrated_scene, scene, args.target_error)
        assert scene.dt is not None
        scene = scene.with_thermo_lines()
        sensors = args.sensors or []
        check_chain_sensors(sensors, scene.n_beads, scene.striker)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    start = time.perf_counter()
    # the force histories kept whole: the default window, widened to the contacts drawn and
    # to the sensor beads' contacts
    window = max(WINDOW_CONTACTS, *args.contacts, *sensors)
    result = run_with_progress(scene, args.out / "lammps", f"chain, {scene.n_beads} beads",
                               window_contacts=window, checkpoint=checkpoint, dump=args.dump)
    wall = time.perf_counter() - start
    summary = {
        "scene": scene.to_dict(),
        "wall_time_s": wall,
        "peak_force_N": result.peak_forces().tolist(),
        "dissipated_J": result.dissipated.tolist(),
        "arrival_time_s": [None if t != t else t for t in result.arrival_times().tolist()],
        "contacts_reached": int(result.reached().sum()),
        "work_J": result.thermo["v_work"][-1],
        "total_dissipated_J": result.thermo["v_dissipated"][-1],
        "energy_closure_error_over_work": result.energy_closure(),
    }
    if scene.striker:
        summary["striker_rebound_velocity_m_s"] = result.striker_rebound_velocity()
    if result.wall is not None:
        summary.update(result.wall.summary())
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1))
    write_tables(result, args.out)    # atoms.csv, contacts.csv: the packing's columns
    if result.wall is not None:
        result.wall.write_csv(args.out / "wall.csv")
    readings = sensor_forces(result, sensors) if sensors else None
    if sensors:
        write_sensors(args.out / "sensors.csv", result.times, sensor_columns(sensors), readings)
    steps = round(result.thermo["Step"][-1])    # scene.steps, or what an adaptive run took
    print(f"granwave chain: {scene.n_beads} beads, {steps} steps in {wall:.1f} s; the wave "
          f"reached {summary['contacts_reached']} contacts; work {summary['work_J']:.4g} J, "
          f"dissipated {summary['total_dissipated_J']:.4g} J")
    print(f"  wrote {args.out}/summary.json, atoms.csv, contacts.csv"
          + (", sensors.csv" if sensors else "") + (", wall.csv" if result.wall else ""))
    if args.figures:
        from granwave.figures import chain as figures

        runs = {f"{scene.model}": result}
        contacts = [c for c in args.contacts if c < scene.n_beads]
        from granwave.figures import traces

        written = [figures.force_history(runs, contacts, args.out / "force_history.png"),
                   figures.force_map(runs, args.out / "force_map.png"),
                   figures.peak_decay(runs, args.out / "peak_force.png")]
        if result.wall is not None:
            written.append(traces.wall_force(result.wall, args.out / "wall_force.png"))
        if sensors:
            written.append(traces.sensor_traces(result.times, sensor_columns(sensors), readings,
                                                args.out / "sensors.png"))
        for f in written:
            print(f"  wrote {f}")
    return 0


def _chain_beads(args: argparse.Namespace) -> dict[str, Any]:
    """ChainScene's beads: from --beads-file (read before any work; the options it replaces
    are refused by name), or --beads, --radius and the material options."""
    from granwave.core.beads import read_beads  # noqa: PLC0415

    if args.beads_file is None:
        return {"n_beads": args.beads, "radius": args.radius, "material": _bead_material(args)}
    given = [o for o in BEADS_FILE_REPLACES if o in getattr(args, "given", [])]
    if given:
        raise UsageError(f"--beads-file {args.beads_file} given with {', '.join(given)}: the "
                         "file gives every bead's radius and material (leave those out)")
    return {"beads": read_beads(args.beads_file)}


def _materials(_args: argparse.Namespace) -> int:
    from granwave.core.material import MATERIALS  # noqa: PLC0415

    print(f"{'name':20s}{'E (GPa)':>9s}{'nu':>6s}{'sigma_y (MPa)':>15s}{'density (kg/m^3)':>18s}")
    for name, m in MATERIALS.items():
        print(f"{name:20s}{m.E / 1e9:>9.4g}{m.nu:>6.3g}{m.sigma_y / 1e6:>15.4g}{m.rho:>18.4g}")
    print("(--E and --sigma-y take Pa; sources and conditions: docs/materials.md)")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from granwave.chain.sweep import CHAIN
    from granwave.core.scene import thermo_every
    from granwave.core.store import Sweep, run_sweep
    from granwave.paper2013.constants import table1_scenes

    comm = _mpi_world()
    rank = 0 if comm is None else comm.Get_rank()
    if args.list:
        if rank != 0:
            return 0
        sweep = Sweep(args.dir, CHAIN)
        if not sweep.runs_dir.is_dir():
            raise UsageError(f"no sweep in {args.dir} (no runs/ directory)")
        keys = sorted(sweep.done_keys())
        print(f"{len(keys)} runs stored in {args.dir}")
        for key in keys:
            meta = sweep.metadata(key)
            s = meta["scene"]
            p = s["P"] if s["P"] is not None else s["impulse"] * 3.141592653589793 / (2 * s["T"])
            stale = _stale(sweep, key)
            print(f"  {key}  {s['model']:8s} N={s['n_beads']:<5d} P={p:<10.4g} T={s['T']:<9.3g}"
                  f" t_end={s['t_end']:<8.3g} {meta['wall_time']:7.1f} s"
                  + (f"  stale: {', '.join(stale)}" if stale else ""))
        return 0
    try:
        scenes = table1_scenes(n_beads=args.beads, t_end=args.t_end,
                               printed=args.printed_impulses, model=args.model,
                               pag_form=args.pag_form, dt=args.dt,
                               sample_every=args.sample_every,
                               thermo_every=thermo_every(round(args.t_end / args.dt), 500))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    workers = _mpi_workers(comm, args.workers, 1)
    start = time.perf_counter()
    keys = run_sweep(scenes, args.dir, CHAIN, workers=workers, progress=rank == 0, comm=comm)
    if rank != 0:
        return 0
    print(f"granwave sweep: {len(keys)} runs stored in {args.dir} "
          f"({time.perf_counter() - start:.0f} s)")
    for key, scene in zip(keys, scenes, strict=True):
        print(f"  {key}  I={scene.total_impulse:.4g} N s  P={scene.amplitude:.4g} N  "
              f"T={scene.T:.3g} s")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from granwave.figures import common
    from granwave.paper2013.reproduce import reproduce

    common.DPI = args.dpi
    comm = _mpi_world()
    workers = _mpi_workers(comm, args.workers, 2)
    try:
        laws = reproduce(args.out, quick=args.quick, sweep_dir=args.sweep, workers=workers,
                         target_error=args.target_error, adaptive=args.adaptive, comm=comm)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if laws is None:                    # a rank of an MPI job other than 0: it ran chains
        return 0
    print("constant                    measured      paper")
    for key in ("a", "b", "C", "transition_contact", "catch_up_contact", "velocity_exponent",
                "velocity_impulse_exponent", "d0", "d1", "d2"):
        e = laws[key]
        value = "-" if e["value"] is None else f"{e['value']:.4g}"
        print(f"  {key:26s}{value:>12s}{e['paper']:>12.4g}  {e['units']}")
    return 0


def _stale(sweep: Any, key: str) -> list[str]:
    """What differs between the code that stored run ``key`` and today's (empty: current)."""
    try:
        return sweep.stale(key)
    except (KeyError, ValueError) as exc:    # a file of an older format
        return [str(exc)]


def _plot(args: argparse.Namespace) -> int:
    from granwave.chain.sweep import CHAIN
    from granwave.core.store import Sweep
    from granwave.figures import chain as figures
    from granwave.paper2013.reproduce import crop

    sweep = Sweep(args.sweep_dir, CHAIN)
    stored = sweep.done_keys()
    if not stored:
        raise UsageError(f"no stored runs in {args.sweep_dir}")
    if args.key:
        keys = args.key
    else:
        keys = sorted(k for k in stored if not _stale(sweep, k))
        if len(keys) < len(stored):
            print(f"granwave plot: {len(stored) - len(keys)} of the {len(stored)} runs in "
                  f"{args.sweep_dir} were stored by other code than today's and are left out "
                  "(granwave sweep --dir DIR --list marks them)", file=sys.stderr)
        if not keys:
            raise UsageError(f"no run in {args.sweep_dir} was stored by today's code: run the "
                             "sweep again")
    missing = [k for k in keys if k not in stored]
    if missing:
        raise UsageError(f"no run {', '.join(missing)} in {args.sweep_dir} "
                         "(granwave sweep --dir DIR --list shows the keys)")
    runs = {}
    for key in keys:
        try:
            r = sweep.load(key)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        name = f"{r.scene.model}, P={r.scene.amplitude:.3g} N, T={r.scene.T:.3g} s"
        runs[name] = crop(r, args.t_max, r.forces.shape[1])
    n = min(r.forces.shape[1] for r in runs.values())
    contacts = [c for c in args.contacts if c <= n]
    if not contacts:
        raise UsageError(f"--contacts {args.contacts}: the runs have only {n} contacts")
    written = [figures.force_history(runs, contacts, args.out / "force_history.png"),
               figures.peak_decay(runs, args.out / "peak_force.png"),
               figures.peak_decay(runs, args.out / "peak_force_loglog.png", loglog=True)]
    if len(runs) <= 4:
        written.append(figures.force_map(runs, args.out / "force_map.png"))
    for f in written:
        print(f"wrote {f}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``granwave`` console script; returns the exit status."""
    ap = _parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["demo"]:
        from granwave import demo

        return demo.main(argv[1:], prog="granwave demo")
    args = ap.parse_args(argv)
    commands = {"chain": _chain, "sweep": _sweep, "reproduce": _reproduce, "plot": _plot,
                "packing": _packing, "materials": _materials}
    try:
        return commands[args.command](args)
    except UsageError as exc:
        ap.exit(2, f"granwave {args.command}: error: {exc}\n")
    except (RuntimeError, ValueError, OSError) as exc:
        print(f"granwave {args.command}: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

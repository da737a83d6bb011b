"""Cost of ``gran/ep pag`` against the built-in Hertz styles, dense plastic and sparse wave scenes.

Three scenes, each run by the wheel's native ``lmp`` in its own process, cases interleaved
and rotated round by round; every ratio is a case's loop (or Pair) time over that of
``gran/hertz/history`` in the same round, reported as median [min-max] over rounds:

``dense``
    ``benchmarks/inputs/dense_plastic.in``: a periodic hexagonal packing of 2000 brass beads,
    just touching, each velocity component drawn in [-2, 2] m/s, 20000 steps of 5 ns, so most
    contacts yield and then unload and reload; cases ``hertz/history``, ``granular``
    (``pair granular hertz/material``) and ``pag``.
``chain``
    ``inputs/chain.in`` through ``benchmarks/inputs/chain_variants.in``: 1000 beads hit by the
    20 kN / 10 us half-sine (``fix halfsine``), 20000 steps; ``hertz/history`` and ``pag``.
``hex``
    ``inputs/packing.in`` (through ``benchmarks/inputs/packing_variants.in`` for the built-in
    style): a free hexagonal packing of 101 x 101 rows, the pulse on one bead, 4000 steps;
    ``hertz/history`` and ``pag``.

Every case runs with ghost velocities (``comm_modify vel yes``), which the built-in styles
need. ``--plugin NAME=PATH`` (repeatable) times the gran/ep cases once per plugin build, in
the same rounds (e.g. a saved build before a change against the installed one); each build is
copied at start, and every round runs fresh copies of those: on this machine two
byte-identical copies of one plugin, in two files, were seen to differ by 1.8x in Pair time
run after run (the placement of the file's pages, presumably), so a single copy per build
can bias a comparison of builds; fresh copies turn that into scatter between rounds. The
thermo output of one gran/ep case must be identical between builds
(printed with 17 digits in the dense scene, with 17 in the chain, 10 in the packing): the
report says whether it is.

Run from the repository root with the environment that has the lammps wheel and granwave::

    .venv/bin/python benchmarks/dense_plastic.py --rounds 5 \
        --plugin before=/tmp/before/granwaveplugin.so --plugin after=installed
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import re
import shutil
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from cost_per_atom_step import (
    Runner,
    cpu_name,
    fmt_spread,
    hertz_kn,
    lammps_version,
    parse_log,
    run_lammps,
    sha256_prefix,
)

from granwave.core.plugin import PLUGIN_NAME, input_path, library_path, mpi_library

INPUTS = Path(__file__).resolve().parent / "inputs"
BASELINE = "hertz/history"
GOAL = 1.2


@dataclass(frozen=True)
class Scene:
    """One benchmarked scene.

    Attributes
    ----------
    name : str
        Label in the report.
    script : Path
        The input run for every case.
    common : dict of str to str
        ``-var`` settings of every case.
    builtin : dict of str to dict of str to str
        Built-in cases (the baseline first) and their own ``-var`` settings.
    granep : dict of str to str
        ``-var`` settings of the gran/ep pag case.
    """

    name: str
    script: Path
    common: dict[str, str]
    builtin: dict[str, dict[str, str]]
    granep: dict[str, str]


def make_scenes(names: Sequence[str], work: Path, dense_steps: int) -> list[Scene]:
    """Return the scenes asked for.

    Parameters
    ----------
    names : sequence of str
        Among ``dense``, ``chain`` and ``hex``.
    work : Path
        Directory for the scenes' output files.
    dense_steps : int
        Steps of the dense scene.

    Returns
    -------
    list of Scene
        In the order asked.
    """
    kn = repr(hertz_kn())
    chain = work / "chain.in"
    shutil.copy2(input_path("chain.in"), chain)
    packing = work / "packing.in"
    shutil.copy2(input_path("packing.in"), packing)
    side = 101
    every: dict[str, Scene] = {
        "dense": Scene(
            "dense", INPUTS / "dense_plastic.in",
            {"steps": str(dense_steps)},
            {BASELINE: {"pair": "hertz/history", "kn": kn}, "granular": {"pair": "granular"}},
            {"pair": "gran/ep", "model": "pag"},
        ),
        "chain": Scene(
            "chain", INPUTS / "chain_variants.in",
            {"input": str(chain), "N": "1000", "t_end": repr(20000 * 5e-9), "dt": "5e-9",
             "comm_vel": "yes", "thermo_every": "1000", "thermo_digits": "17",
             "out": str(work)},
            {BASELINE: {"pair": "hertz/history", "kn": kn}},
            {"model": "pag"},
        ),
        "hex": Scene(
            "hex", INPUTS / "packing_variants.in",
            {"input": str(packing), "nx": str(side), "ny": str(side), "dt": "5e-9",
             "t_end": repr(4000 * 5e-9), "thermo_every": "1000", "out": str(work)},
            {BASELINE: {"pair": "hertz/history", "kn": kn}},
            {"model": "pag"},
        ),
    }
    return [every[n] for n in names]


def plugin_runner(name: str, source: Path, work: Path) -> Runner:
    """Run the wheel's native ``lmp`` on a private copy of one plugin build.

    Parameters
    ----------
    name : str
        Label of the build.
    source : Path
        The build's ``granwaveplugin.so``.
    work : Path
        Directory that receives ``plugin-NAME/granwaveplugin.so``.

    Returns
    -------
    Runner
        The executable with ``LD_LIBRARY_PATH`` (MPICH) and ``LAMMPS_PLUGIN_PATH`` set.
    """
    import importlib.util  # noqa: PLC0415

    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("the lammps wheel is not installed")
    exe = Path(next(iter(spec.submodule_search_locations))) / "lmp"
    plugin_dir = work / f"plugin-{name}"
    plugin_dir.mkdir(parents=True, exist_ok=True)
    copy = plugin_dir / PLUGIN_NAME
    shutil.copy2(source, copy)
    env = dict(os.environ)
    mpi_dir = os.path.dirname(mpi_library())
    old = env.get("LD_LIBRARY_PATH", "")
    env["LD_LIBRARY_PATH"] = f"{mpi_dir}:{old}" if old else mpi_dir
    env["LAMMPS_PLUGIN_PATH"] = str(plugin_dir)
    return Runner(str(exe), env, f"{name}: copy of {source}, sha256 {sha256_prefix(copy)}",
                  str(plugin_dir))


def thermo_block(log: str) -> str:
    """Return the thermo lines of the last run in a LAMMPS log.

    Parameters
    ----------
    log : str
        Log file contents.

    Returns
    -------
    str
        The lines from the last ``Step`` header up to ``Loop time of``.
    """
    head = log.rfind("\n   Step ")
    if head < 0:
        head = log.rfind("Step ")
    return log[head:log.find("Loop time of", head)]


@dataclass
class Sample:
    """One timed run.

    Attributes
    ----------
    loop : float
        Loop time (s).
    pair : float
        Pair time (s).
    thermo : str
        The thermo lines.
    atom_steps : int
        Atoms times steps, from the log's "Loop time" line.
    """

    loop: float
    pair: float
    thermo: str
    atom_steps: int


def run_scene(scene: Scene, runners: dict[str, Runner], rounds: int,
              work: Path) -> dict[str, list[Sample]]:
    """Time every case of a scene, interleaved and rotated round by round.

    Parameters
    ----------
    scene : Scene
        The scene.
    runners : dict of str to Runner
        One per plugin build (its snapshot); every round runs a fresh copy of each snapshot
        (see the module's notes), and the built-in cases use the first.
    rounds : int
        Rounds.
    work : Path
        Directory for logs.

    Returns
    -------
    dict of str to list of Sample
        Per case (built-in names, then ``pag[BUILD]``), one sample per round.
    """
    first = next(iter(runners))
    cases: list[tuple[str, str, dict[str, str]]] = [
        (name, first, {**scene.common, **extra}) for name, extra in scene.builtin.items()
    ]
    cases += [(f"pag[{b}]", b, {**scene.common, **scene.granep}) for b in runners]
    out: dict[str, list[Sample]] = {name: [] for name, _, _ in cases}
    for rnd in range(rounds):
        fresh = {b: plugin_runner(f"{b}-{scene.name}{rnd + 1}",
                                  Path(r.plugin_dir) / PLUGIN_NAME, work)
                 for b, r in runners.items()}
        shift = rnd % len(cases)
        for name, build, variables in cases[shift:] + cases[:shift]:
            tag = f"{scene.name}_" + re.sub(r"[^A-Za-z0-9]+", "_", name)
            log = run_lammps(fresh[build], scene.script, variables, work, tag)
            t = parse_log(log)
            m = re.findall(r"Loop time of \S+ on \d+ procs for (\d+) steps with (\d+) atoms", log)
            atom_steps = int(m[-1][0]) * int(m[-1][1])
            out[name].append(Sample(t.loop, t.seconds["Pair"], thermo_block(log), atom_steps))
        loops = ", ".join(f"{n} {s[-1].loop:.3f}" for n, s in out.items())
        print(f"{scene.name} round {rnd + 1}/{rounds}: loop s: {loops}", file=sys.stderr,
              flush=True)
    return out


def report_scene(scene: Scene, samples: dict[str, list[Sample]]) -> list[str]:
    """Markdown table of one scene.

    Parameters
    ----------
    scene : Scene
        The scene.
    samples : dict of str to list of Sample
        Output of :func:`run_scene`.

    Returns
    -------
    list of str
        Lines.
    """
    base = samples[BASELINE]
    lines = [
        f"### {scene.name}: {base[0].atom_steps} atom-steps, {len(base)} rounds",
        "",
        "| case | loop ns/atom-step | loop ratio | Pair ratio |",
        "|---|---|---|---|",
    ]
    for name, runs in samples.items():
        ns = [s.loop / s.atom_steps * 1e9 for s in runs]
        ratio = [s.loop / b.loop for s, b in zip(runs, base, strict=True)]
        pratio = [s.pair / b.pair for s, b in zip(runs, base, strict=True)]
        lines.append(f"| {name} | {fmt_spread(ns)} | {fmt_spread(ratio)} | {fmt_spread(pratio)} |")
    builds = [n for n in samples if n.startswith("pag[")]
    if len(builds) > 1:
        ref = samples[builds[0]][0].thermo
        same = all(s.thermo == ref for n in builds for s in samples[n])
        lines += ["", f"- thermo output of {', '.join(builds)}: "
                  + ("identical in every round" if same else "DIFFERS")]
        for n in builds[1:]:
            r = [s.loop / b.loop for s, b in zip(samples[n], samples[builds[0]], strict=True)]
            lines.append(f"- {n} / {builds[0]} loop time: {fmt_spread(r)}")
    lines.append("")
    return lines


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; ``sys.argv[1:]`` by default.

    Returns
    -------
    argparse.Namespace
        The options.
    """
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--scenes", nargs="+", default=["dense", "chain", "hex"],
                        choices=["dense", "chain", "hex"], help="scenes to run (all)")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds (5)")
    parser.add_argument("--dense-steps", type=int, default=20000,
                        help="steps of the dense scene (20000)")
    parser.add_argument("--plugin", action="append", default=[], metavar="NAME=PATH",
                        help="a plugin build to time the gran/ep cases with; PATH 'installed' "
                        "is the installed one (default: installed only)")
    parser.add_argument("--out", type=Path, default=None, help="write the markdown here")
    parser.add_argument("--workdir", type=Path, default=None,
                        help="keep inputs and logs here (a temporary directory otherwise)")
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.dense_steps < 1:
        parser.error(f"need rounds >= 1 and dense-steps >= 1, got {args.rounds}, "
                     f"{args.dense_steps}")
    for item in args.plugin:
        if "=" not in item:
            parser.error(f"--plugin takes NAME=PATH, got {item}")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the scenes and print (and optionally write) the report.

    Parameters
    ----------
    argv : sequence of str, optional
        Command-line arguments.

    Returns
    -------
    int
        Exit status.
    """
    args = parse_args(argv)
    started = dt.datetime.now(dt.timezone.utc)
    builds = dict(item.split("=", 1) for item in args.plugin) or {"installed": "installed"}
    with tempfile.TemporaryDirectory(prefix="granwave_dense_") as tmp:
        work = (args.workdir or Path(tmp)).resolve()
        work.mkdir(parents=True, exist_ok=True)
        runners = {
            name: plugin_runner(
                name, Path(library_path(PLUGIN_NAME)) if path == "installed" else Path(path),
                work)
            for name, path in builds.items()
        }
        lines = [
            "## pag against the built-in Hertz styles: dense plastic and sparse wave scenes",
            "",
            f"- date: {started:%Y-%m-%d %H:%M} UTC; machine: {cpu_name()}, {os.cpu_count()} "
            f"cores, {platform.system()} {platform.release()}; LAMMPS "
            f"{lammps_version(next(iter(runners.values())))}, 1 MPI task",
            *(f"- plugin {r.plugin}" for r in runners.values()),
            "- ratio: loop (Pair) time over gran/hertz/history's in the same round; "
            "median [min-max] over rounds",
            "",
        ]
        for scene in make_scenes(args.scenes, work, args.dense_steps):
            lines += report_scene(scene, run_scene(scene, runners, args.rounds, work))
        builds_last = [f"pag[{b}]" for b in runners]
        lines.append(f"goal: pag <= {GOAL}x gran/hertz/history in the dense scene "
                     f"({', '.join(builds_last)})")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

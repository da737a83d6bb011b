"""Cost of ``gran/ep pag`` against the built-in Hertz styles, dense plastic and sparse wave scenes.

Three scenes, each run by the wheel's native ``lmp`` in its own process, cases interleaved
and rotated round by round; every ratio is a case's loop (or Pair) time over that of
``gran/hertz/history`` in the same round, reported as median [min-max] over rounds:

``dense``
    ``benchmarks/inputs/dense_plastic.in``: a periodic hexagonal packing of 2000 brass beads,
    just touching, each velocity component drawn in [-2, 2] m/s, 20000 steps of 5 ns, so most
    contacts yield and then unload and reload; cases ``hertz/history``, ``granular``
    (``pair granular hertz/material``), ``pag`` and ``pag trapezoid`` (``loading_work
    trapezoid``: the loading work by the trapezoid instead of the exact integral).
``chain``
    ``inputs/chain.in`` through ``benchmarks/inputs/chain_variants.in``: 1000 beads hit by the
    20 kN / 10 us half-sine (``fix halfsine``), 20000 steps; ``hertz/history``, ``pag`` and
    ``pag trapezoid``.
``hex``
    ``inputs/packing.in`` (through ``benchmarks/inputs/packing_variants.in`` for the built-in
    style): a free hexagonal packing of 101 x 101 rows, the pulse on one bead, 4000 steps;
    ``hertz/history``, ``pag`` and ``pag trapezoid``.

Every case runs with ghost velocities (``comm_modify vel yes``), which the built-in styles
need. ``--plugin NAME=PATH`` (repeatable) times the gran/ep cases once per plugin build, in
the same rounds (e.g. a saved build before a change against the installed one); each build is
copied at start, and every round runs fresh copies of those: on this machine two
byte-identical copies of one plugin, in two files, were seen to differ by 1.8x in Pair time
run after run (the placement of the file's pages, presumably), so a single copy per build
can bias a comparison of builds; fresh copies turn that into scatter between rounds. The
thermo output of one gran/ep case is compared between builds
(printed with 17 digits in the dense scene, with 17 in the chain, 10 in the packing): the
report names the columns that are identical and how far the others differ.

``--callgrind`` counts instructions instead (valgrind's callgrind, whole run, each case once:
free of the timing noise of a shared machine); the dense scene is then 10 x 20 beads (200,
the same density and contacts per bead) unless ``--dense-size`` says otherwise.

Run from the repository root with the environment that has the lammps wheel and granwave::

    .venv/bin/python benchmarks/dense_plastic.py --rounds 5 \
        --plugin before=/tmp/before/granwaveplugin.so --plugin after=installed
    .venv/bin/python benchmarks/dense_plastic.py --callgrind --scenes dense
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import re
import shutil
import subprocess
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

from granwave.core.logs import parse_thermo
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
    granep : dict of str to dict of str to str
        gran/ep cases (``pag`` first) and their own ``-var`` settings.
    """

    name: str
    script: Path
    common: dict[str, str]
    builtin: dict[str, dict[str, str]]
    granep: dict[str, dict[str, str]]


def pag_cases(**common: str) -> dict[str, dict[str, str]]:
    """The gran/ep cases of a scene: pag with either loading-work rule."""
    return {"pag": {**common, "model": "pag"},
            "pag trapezoid": {**common, "model": "pag", "loading_work": "trapezoid"}}


def make_scenes(names: Sequence[str], work: Path, dense_steps: int,
                dense_size: tuple[int, int] = (40, 50)) -> list[Scene]:
    """Return the scenes asked for.

    Parameters
    ----------
    names : sequence of str
        Among ``dense``, ``chain`` and ``hex``.
    work : Path
        Directory for the scenes' output files.
    dense_steps : int
        Steps of the dense scene.
    dense_size : tuple of int
        Beads per row and rows of the dense scene.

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
            {"steps": str(dense_steps), "nx": str(dense_size[0]), "ny": str(dense_size[1])},
            {BASELINE: {"pair": "hertz/history", "kn": kn}, "granular": {"pair": "granular"}},
            pag_cases(pair="gran/ep"),
        ),
        "chain": Scene(
            "chain", INPUTS / "chain_variants.in",
            {"input": str(chain), "N": "1000", "t_end": repr(20000 * 5e-9), "dt": "5e-9",
             "comm_vel": "yes", "thermo_every": "1000", "thermo_digits": "17",
             "out": str(work)},
            {BASELINE: {"pair": "hertz/history", "kn": kn}},
            pag_cases(),
        ),
        "hex": Scene(
            "hex", INPUTS / "packing_variants.in",
            {"input": str(packing), "nx": str(side), "ny": str(side), "dt": "5e-9",
             "t_end": repr(4000 * 5e-9), "thermo_every": "1000", "out": str(work)},
            {BASELINE: {"pair": "hertz/history", "kn": kn}},
            pag_cases(),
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


def thermo_agreement(ref: str, runs: Sequence[str]) -> str:
    """Say how far thermo blocks agree with a reference block, column by column.

    Parameters
    ----------
    ref : str
        The reference block (:func:`thermo_block`).
    runs : sequence of str
        The blocks to compare with it.

    Returns
    -------
    str
        "identical in every round", or the columns that are bitwise equal and the largest
        relative difference of each other column; "DIFFERS" if the blocks do not even have
        the same shape.
    """
    if all(r == ref for r in runs):
        return "identical in every round"
    base = parse_thermo(ref)
    worst = dict.fromkeys(base, 0.0)
    for run in runs:
        cols = parse_thermo(run)
        if list(cols) != list(base) or any(len(cols[n]) != len(base[n]) for n in base):
            return "DIFFERS"
        for name, column in cols.items():
            for v, b in zip(column, base[name], strict=True):
                if v != b:
                    worst[name] = max(worst[name], abs(v - b) / max(abs(b), 1e-300))
    equal = [n for n, w in worst.items() if w == 0.0]
    other = [f"{n} by <= {w:.1e} relative" for n, w in worst.items() if w > 0.0]
    return f"{', '.join(equal)} identical in every round; {', '.join(other)}"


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
        Per case (built-in names, then ``pag[BUILD]``, ``pag trapezoid[BUILD]``), one sample
        per round.
    """
    first = next(iter(runners))
    cases: list[tuple[str, str, dict[str, str]]] = [
        (name, first, {**scene.common, **extra}) for name, extra in scene.builtin.items()
    ]
    cases += [(f"{g}[{b}]", b, {**scene.common, **extra})
              for g, extra in scene.granep.items() for b in runners]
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
    notes = []
    for g in scene.granep:
        builds = [n for n in samples if n.startswith(f"{g}[")]
        if len(builds) > 1:
            ref = samples[builds[0]][0].thermo
            runs = [s.thermo for n in builds for s in samples[n]]
            notes.append(f"- thermo output of {', '.join(builds)}: "
                         + thermo_agreement(ref, runs))
            for n in builds[1:]:
                r = [s.loop / b.loop for s, b in zip(samples[n], samples[builds[0]], strict=True)]
                notes.append(f"- {n} / {builds[0]} loop time: {fmt_spread(r)}")
    if notes:
        lines += ["", *notes]
    lines.append("")
    return lines


def count_instructions(scene: Scene, runners: dict[str, Runner],
                       work: Path) -> dict[str, tuple[float, int]]:
    """Instructions of every case of a scene, each run once under callgrind.

    Parameters
    ----------
    scene : Scene
        The scene.
    runners : dict of str to Runner
        One per plugin build; the built-in cases use the first.
    work : Path
        Directory for logs and callgrind files.

    Returns
    -------
    dict of str to tuple of (float, int)
        Per case: instructions of the whole run (Ir), atom-steps.
    """
    first = next(iter(runners))
    cases = [(name, first, {**scene.common, **extra}) for name, extra in scene.builtin.items()]
    cases += [(f"{g}[{b}]", b, {**scene.common, **extra})
              for g, extra in scene.granep.items() for b in runners]
    out: dict[str, tuple[float, int]] = {}
    for name, build, variables in cases:
        tag = f"cg_{scene.name}_" + re.sub(r"[^A-Za-z0-9]+", "_", name)
        runner = runners[build]
        counts, log = work / f"{tag}.callgrind", work / f"{tag}.log"
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={counts}", runner.exe,
               "-in", str(scene.script), "-log", str(log), "-screen", "none", "-nocite"]
        for key, value in variables.items():
            cmd += ["-var", key, value]
        subprocess.run(cmd, cwd=work, env=runner.env, check=True, capture_output=True)
        total = [line for line in counts.read_text().splitlines()
                 if line.startswith(("summary:", "totals:"))]
        m = re.findall(r"Loop time of \S+ on \d+ procs for (\d+) steps with (\d+) atoms",
                       log.read_text())
        out[name] = (float(total[-1].split()[1]), int(m[-1][0]) * int(m[-1][1]))
        print(f"{scene.name} {name}: {out[name][0]:.4g} Ir", file=sys.stderr, flush=True)
    return out


def report_instructions(scene: Scene, counts: dict[str, tuple[float, int]]) -> list[str]:
    """Markdown table of one scene's instruction counts.

    Parameters
    ----------
    scene : Scene
        The scene.
    counts : dict of str to tuple of (float, int)
        Output of :func:`count_instructions`.

    Returns
    -------
    list of str
        Lines.
    """
    base = counts[BASELINE][0]
    lines = [
        f"### {scene.name}: {counts[BASELINE][1]} atom-steps, callgrind (whole run)",
        "",
        "| case | Ir | Ir / atom-step | ratio |",
        "|---|---|---|---|",
    ]
    for name, (ir, atom_steps) in counts.items():
        lines.append(f"| {name} | {ir:.4g} | {ir / atom_steps:.0f} | {ir / base:.3f} |")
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
    parser.add_argument("--dense-size", type=int, nargs=2, default=None, metavar=("NX", "NY"),
                        help="beads per row and rows of the dense scene (40 50; with "
                        "--callgrind 10 20)")
    parser.add_argument("--callgrind", action="store_true",
                        help="count instructions (each case once under callgrind) instead "
                        "of timing rounds")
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
            ("- ratio: instructions of the whole run over gran/hertz/history's"
             if args.callgrind else
             "- ratio: loop (Pair) time over gran/hertz/history's in the same round; "
             "median [min-max] over rounds"),
            "",
        ]
        size = args.dense_size or ((10, 20) if args.callgrind else (40, 50))
        for scene in make_scenes(args.scenes, work, args.dense_steps, tuple(size)):
            if args.callgrind:
                lines += report_instructions(scene, count_instructions(scene, runners, work))
            else:
                lines += report_scene(scene, run_scene(scene, runners, args.rounds, work))
        builds_last = [f"{g}[{b}]" for g in ("pag", "pag trapezoid") for b in runners]
        lines.append(f"goal: pag <= {GOAL}x gran/hertz/history in the dense scene "
                     f"({', '.join(builds_last)})")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

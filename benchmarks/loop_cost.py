"""One run of the installed ``inputs/chain.in`` for a cost benchmark: its loop time, or the
instructions its loop executes (valgrind's callgrind, free of the timing noise of a shared
machine). ``mixed_cost.py`` and ``wall_cost.py`` measure with it."""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

import lammps

from granwave.chain.scene import ChainScene
from granwave.core.logs import loop_time
from granwave.core.plugin import input_path, mpi_library, plugin_dir

BIN = Path(sys.executable).parent


def run_case(scene: ChainScene, workdir: Path, callgrind: bool = False) -> float:
    """Loop time (s) of one run of chain.in for ``scene`` in ``workdir``; with ``callgrind``,
    the instructions executed inside ``Verlet::run`` instead (valgrind, free of timing noise)."""
    log = workdir / "log.lammps"
    cmd = [str(BIN / "lmp"), "-in", input_path("chain.in"), "-log", str(log), "-screen", "none"]
    for key, value in scene.variables(str(workdir)).items():
        cmd += ["-var", key, value]
    env = None
    if callgrind:
        # the wheel's own binary (its lmp script starts it as a child), told where libmpi and
        # the plugin are, as docs/performance.md's profile runs it
        out = workdir / "callgrind.out"
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
               "--toggle-collect=LAMMPS_NS::Verlet::run*",
               str(Path(lammps.__file__).parent / "lmp"), *cmd[1:]]
        env = {**os.environ, "LD_LIBRARY_PATH": os.path.dirname(mpi_library()),
               "LAMMPS_PLUGIN_PATH": plugin_dir()}
    subprocess.run(cmd, check=True, cwd=workdir, capture_output=True, text=True, env=env)
    if callgrind:
        summary = [line for line in out.read_text().splitlines()
                   if line.startswith(("summary:", "totals:"))]
        return float(summary[-1].split()[1])
    return loop_time(log.read_text())


def parser(doc: str | None, t_end: float) -> argparse.ArgumentParser:
    """The options every cost benchmark on this runner takes."""
    ap = argparse.ArgumentParser(description=doc,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5, help="interleaved rounds")
    ap.add_argument("--t-end", type=float, default=t_end, help="simulated time (s)")
    ap.add_argument("--out", type=Path, help="write the markdown here")
    ap.add_argument("--callgrind", action="store_true",
                    help="count the instructions of the loop (valgrind) instead of timing it; "
                         "one round suffices (the counts do not vary)")
    return ap


def interleaved(cases: dict[str, ChainScene], dirs: dict[str, Path], baseline: str,
                repeats: int, callgrind: bool) -> tuple[dict[str, list[float]],
                                                         dict[str, list[float]]]:
    """Run every case ``repeats`` times, the order rotated each round, each in its directory;
    the values (loop times or instructions) and their ratios to ``baseline``'s of the round."""
    names = list(cases)
    values: dict[str, list[float]] = {n: [] for n in names}
    ratios: dict[str, list[float]] = {n: [] for n in names}
    for r in range(repeats):
        order = names[r % len(names):] + names[: r % len(names)]
        this = {n: run_case(cases[n], dirs[n], callgrind) for n in order}
        for n in names:
            values[n].append(this[n])
            ratios[n].append(this[n] / this[baseline])
        print(f"round {r + 1}/{repeats} done", file=sys.stderr, flush=True)
    return values, ratios


def table(title: str, baseline: str, values: dict[str, list[float]],
          ratios: dict[str, list[float]], callgrind: bool) -> list[str]:
    """The markdown table of :func:`interleaved`'s results, median [min-max] of the ratios."""
    what = "loop instructions (median)" if callgrind else "loop time (s, median)"
    lines = [title, "", f"| case | {what} | ratio to {baseline} (median [min-max]) |",
             "|---|---|---|"]
    for n, rs in ratios.items():
        lines.append(f"| {n} | {statistics.median(values[n]):.4g} | "
                     f"{statistics.median(rs):.4f} [{min(rs):.4f}-{max(rs):.4f}] |")
    return lines


def report(lines: list[str], out: Path | None) -> None:
    """Print the report's lines and, if ``out`` is given, write them there."""
    text = "\n".join(lines)
    print(text)
    if out:
        out.write_text(text + "\n")

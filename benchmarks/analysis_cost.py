"""What the per-contact analysis costs beside the simulation, as ratios measured in one script.

For each case three runs are made, interleaved (in an order rotated each round), ``--repeats``
times:

- ``sim``: the input alone, without per-contact output (``-var contacts_dump no``): LAMMPS'
  loop time ``L`` is the simulation's cost;
- ``text``: what granwave did before the in-process samples: the input writing
  ``contacts.dump`` (%.12g), then the streaming analysis of that dump (three passes through
  :func:`granwave.core.dumps.contact_frames`; for a packing a pass before them to find the
  contacts);
- ``samples``: what ``granwave chain``/``packing`` do now (:func:`granwave.chain.run_scene`;
  for a packing the run and :func:`granwave.packing.run.collect`, as the text run reads the
  same files, neither writing the outputs): the samples spooled by fix samples/gran_ep
  (:mod:`granwave.core.samples`), no text dump.

Each is reported as its wall time over the ``sim`` run's loop time of the same round (median
[min-max] over rounds); for ``samples`` also its wall time over its own loop time (the
issue's measure, which leaves the samples' cost inside the loop out) and its loop time over
``L`` (the fix runs inside the loop); and, less sensitive to other jobs on a shared
machine, the CPU time of the process over the ``sim`` run's (whole runs, setup included).
Cases: the 400-bead chain for 2 ms at the automatic step for 1e-3 and at 5 ns, and a
317 x 316 (1e5-grain) hexagonal packing for 100 us at the automatic step. Usage::

    python benchmarks/analysis_cost.py --repeats 3 --out /tmp/analysis_cost.md
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from granwave.chain import ChainScene, run_scene
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_frames, read_atoms
from granwave.core.logs import loop_time, parse_thermo
from granwave.core.plugin import input_path
from granwave.core.runtime import run_input
from granwave.core.samples import sample_variables
from granwave.core.streaming import analyse_contacts
from granwave.packing import PackingScene
from granwave.packing.run import collect


def chain_case(scene: ChainScene) -> dict[str, Callable[[Path], tuple[float, float]]]:
    """The three runs of a chain scene: each returns (wall, loop) in seconds."""
    def sim(work: Path) -> tuple[float, float]:
        v = {**scene.variables(str(work)), "contacts_dump": "no"}
        start = time.perf_counter()
        run_input(input_path("chain.in"), v, scene.steps, work / "log.lammps",
                  t_end=scene.t_end if scene.adaptive else None)
        return time.perf_counter() - start, loop_time((work / "log.lammps").read_text())

    def text(work: Path) -> tuple[float, float]:
        start = time.perf_counter()
        run_input(input_path("chain.in"), scene.variables(str(work)), scene.steps,
                  work / "log.lammps", t_end=scene.t_end if scene.adaptive else None)
        index = ContactIndex.chain(scene.n_beads)
        dump = work / "contacts.dump"
        analyse_contacts(lambda: contact_frames(dump, index, scene.dt), index.pairs,
                         window_contacts=200, overlaps=True)
        return time.perf_counter() - start, loop_time((work / "log.lammps").read_text())

    def samples(work: Path) -> tuple[float, float]:
        start = time.perf_counter()
        run_scene(scene, work)
        return time.perf_counter() - start, loop_time((work / "log.lammps").read_text())

    return {"sim": sim, "text": text, "samples": samples}


def packing_case(scene: PackingScene) -> dict[str, Callable[[Path], tuple[float, float]]]:
    """The three runs of a packing scene (each reads what ``collect`` reads: the packing's
    atoms, the loaded beads, the thermo log and the contacts; none writes the outputs)."""
    def lammps_only(work: Path, extra: dict[str, str]) -> float:
        (work / "lammps").mkdir(parents=True, exist_ok=True)
        v = {**scene.variables(str(work / "lammps")), **extra}
        run_input(input_path("packing.in"), v, scene.steps, work / "lammps" / "log.lammps")
        return loop_time((work / "lammps" / "log.lammps").read_text())

    def sim(work: Path) -> tuple[float, float]:
        start = time.perf_counter()
        loop = lammps_only(work, {"contacts_dump": "no"})
        return time.perf_counter() - start, loop

    def text(work: Path) -> tuple[float, float]:
        start = time.perf_counter()
        loop = lammps_only(work, {})
        lmp = work / "lammps"
        (frame,) = list(read_atoms(lmp / "atoms0.dump"))
        (load0,) = list(read_atoms(lmp / "load0.dump"))
        parse_thermo((lmp / "log.lammps").read_text(), last_only=False)
        dump = lmp / "contacts.dump"
        index = ContactIndex(grow=True)
        for _ in contact_frames(dump, index, scene.dt):
            pass
        index.grow = False
        analyse_contacts(lambda: contact_frames(dump, index, scene.dt), index.pairs,
                         window_contacts=0, overlaps=True)
        return time.perf_counter() - start, loop

    def samples(work: Path) -> tuple[float, float]:
        start = time.perf_counter()
        loop = lammps_only(work, sample_variables(False))
        collect(scene, work / "lammps", 0)
        return time.perf_counter() - start, loop

    return {"sim": sim, "text": text, "samples": samples}


CASES: dict[str, Callable[[], Any]] = {
    "chain 400, 2 ms, automatic step (1e-3)": lambda: chain_case(
        ChainScene(n_beads=400, t_end=2e-3, target_error=1e-3)),
    "chain 400, 2 ms, 5 ns": lambda: chain_case(ChainScene(n_beads=400, t_end=2e-3, dt=5e-9)),
    "hex packing 317 x 316, 100 us, automatic step (1e-3)": lambda: packing_case(
        PackingScene(lattice="hex", across=317, rows=316, load="bead", t_end=100e-6,
                     target_error=1e-3)),
}


def _fmt(values: list[float]) -> str:
    return f"{statistics.median(values):.3f} [{min(values):.3f}-{max(values):.3f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", default="all", help="comma-separated case numbers (1..3)")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    names = list(CASES)
    chosen = names if args.cases == "all" else [names[int(k) - 1] for k in args.cases.split(",")]
    lines = ["| case | text wall / L | samples wall / L | samples wall / own loop | samples "
             "loop / L | text CPU / sim CPU | samples CPU / sim CPU | L (s) |",
             "|---|---|---|---|---|---|---|---|"]
    for name in chosen:
        runs = CASES[name]()
        ratios: dict[str, list[float]] = {k: [] for k in ("text", "samples", "own", "loop",
                                                              "cpu_text", "cpu")}
        base: list[float] = []
        for r in range(args.repeats):
            with tempfile.TemporaryDirectory() as tmp:
                got = {}
                order = list(runs)[r % len(runs):] + list(runs)[:r % len(runs)]  # rotated
                for k in order:
                    f = runs[k]
                    (Path(tmp) / k).mkdir()
                    cpu = time.process_time()
                    got[k] = (*f(Path(tmp) / k), time.process_time() - cpu)
            loop0 = got["sim"][1]
            base.append(loop0)
            ratios["text"].append(got["text"][0] / loop0)
            ratios["samples"].append(got["samples"][0] / loop0)
            # the measure: a run's wall time over its own loop time
            ratios["own"].append(got["samples"][0] / got["samples"][1])
            ratios["loop"].append(got["samples"][1] / loop0)
            # CPU seconds of the process over the sim run's (the whole run, setup included):
            # less sensitive than wall time to other jobs on a shared machine
            ratios["cpu_text"].append(got["text"][2] / got["sim"][2])
            ratios["cpu"].append(got["samples"][2] / got["sim"][2])
            print(name, {k: tuple(round(x, 3) for x in v) for k, v in got.items()}, flush=True)
        lines.append(f"| {name} | {_fmt(ratios['text'])} | {_fmt(ratios['samples'])} | "
                     f"{_fmt(ratios['own'])} | {_fmt(ratios['loop'])} | "
                     f"{_fmt(ratios['cpu_text'])} | "
                     f"{_fmt(ratios['cpu'])} | {_fmt(base)} |")
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()

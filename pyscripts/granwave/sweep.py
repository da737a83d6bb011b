"""Sweeps: many chain scenes, each run once, each finished run stored atomically as one file.

A sweep lives in a directory::

    <directory>/
        runs/<key>.npz      one finished run: its arrays and a JSON metadata string
        scratch/<key>/      LAMMPS log and dump of a run in progress (removed once stored)
        journal.jsonl       one line per stored run: key, wall time, date, process id
        .lock               held by the :func:`run_sweep` working on the directory

The key of a run is a hash of its scene (:func:`scene_key`), so a scene already stored is never
run again: a sweep that was interrupted (even by SIGKILL) is resumed by calling
:func:`run_sweep` again with the same scenes. A run file appears only once it is complete
(written to a temporary file in ``runs/`` and renamed); temporary files and scratch
directories left by an interrupted sweep are removed when the next one starts.

The key depends on the scene only, not on the granwave or LAMMPS version, which are recorded
in the metadata of each run.
"""

from __future__ import annotations

import datetime as _dt
import fcntl
import hashlib
import json
import math
import multiprocessing
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import granwave
from granwave import driver
from granwave.driver import ChainResult
from granwave.scene import ChainScene

# version of the layout of a run file (bumped if the arrays or metadata change meaning)
FORMAT = 1

_KEY_RE = re.compile(r"[0-9a-f]{16}")
_TMP_SUFFIX = ".tmp"
_ARRAYS = ("times", "forces", "dissipated", "contact_x")

# the paper's Table 1: impulse I (N s) and the amplitudes P (N) applied with it. The impulses
# are printed to 3 digits; they are 2 P T / pi of round pulse durations (P = 20 kN with
# T = 10 us gives 0.4/pi = 0.12732 N s, Sect. 3.2; P = 2 kN with 10 us gives 0.04/pi, Sect. 3.3)
TABLE1: tuple[tuple[float, float, tuple[float, ...]], ...] = (
    # (impulse as printed, impulse 2 P T / pi, amplitudes)
    (0.127, 0.4 / math.pi, (2e5, 2e4, 1e4, 2e3)),
    (0.0637, 0.2 / math.pi, (5e5, 1e5, 1e4, 5e3)),
    (0.0127, 0.04 / math.pi, (2e4, 2e3)),
)


def _canonical(value: Any) -> Any:
    """Plain data in one spelling per value: ints as floats (``P=20000`` and ``P=20000.0``
    define the same run and compare equal), ``-0.0`` as ``0.0``."""
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int | float):
        return float(value) + 0.0
    raise TypeError(f"cannot key a scene holding {type(value).__name__} value {value!r}")


def scene_key(scene: ChainScene) -> str:
    """Stable key of a scene: the first 16 hex digits of the sha256 of its sorted JSON.

    Equal scenes have equal keys (numbers are compared by value, so ``P=20000`` and
    ``P=20000.0`` share a key); any changed parameter changes the key.

    Parameters
    ----------
    scene : ChainScene
        The scene.

    Returns
    -------
    str
        16 lowercase hex digits.

    Raises
    ------
    ValueError
        If the scene holds a non-finite number (it has no JSON form).
    """
    try:
        text = json.dumps(_canonical(scene.to_dict()), sort_keys=True, separators=(",", ":"),
                          allow_nan=False)
    except ValueError as exc:
        raise ValueError(f"scene has a non-finite parameter and cannot be keyed: {scene}") from exc
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class Sweep:
    """Stored runs of a sweep directory.

    Parameters
    ----------
    directory : str or Path
        The sweep directory (created on the first :meth:`store`).
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.runs_dir = self.directory / "runs"
        self.scratch_dir = self.directory / "scratch"
        self.journal = self.directory / "journal.jsonl"

    def path(self, key: str) -> Path:
        """File of the run ``key`` (whether or not it exists)."""
        if not _KEY_RE.fullmatch(key):
            raise ValueError(f"not a run key (16 lowercase hex digits): {key!r}")
        return self.runs_dir / f"{key}.npz"

    def scratch(self, key: str) -> Path:
        """Scratch directory of the run ``key`` (LAMMPS log and dump while it runs)."""
        return self.scratch_dir / self.path(key).stem

    def done_keys(self) -> set[str]:
        """Keys of the finished runs (temporary files of unfinished writes are not runs)."""
        if not self.runs_dir.is_dir():
            return set()
        return {p.stem for p in self.runs_dir.iterdir()
                if p.suffix == ".npz" and _KEY_RE.fullmatch(p.stem) and p.is_file()}

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and bool(_KEY_RE.fullmatch(key)) and self.path(key).is_file()

    def store(self, result: ChainResult, wall_time: float) -> str:
        """Store a finished run atomically as ``runs/<key>.npz`` (replacing any earlier one).

        The file holds the arrays ``times``, ``forces``, ``dissipated``, ``contact_x`` and
        ``thermo`` (rows of thermo output, columns named in the metadata) and ``metadata``, a
        JSON string with the scene dict, the granwave and LAMMPS versions, the wall time and
        the date. It is written to a temporary file in ``runs/`` and renamed, so it either
        exists complete or not at all. A line is then appended to ``journal.jsonl``.

        Parameters
        ----------
        result : ChainResult
            The run.
        wall_time : float
            Wall-clock time the run took (s).

        Returns
        -------
        str
            The key of the run.
        """
        if not (math.isfinite(wall_time) and wall_time >= 0):
            raise ValueError(f"wall_time must be finite and >= 0, got {wall_time}")
        key = scene_key(result.scene)
        columns = list(result.thermo)
        lengths = {len(result.thermo[c]) for c in columns}
        if len(lengths) > 1:
            raise ValueError(f"thermo columns of unequal lengths {sorted(lengths)}")
        thermo = np.array([result.thermo[c] for c in columns], dtype=np.float64).T
        date = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        meta = {
            "format": FORMAT,
            "key": key,
            "scene": result.scene.to_dict(),
            "granwave_version": granwave.__version__,
            "lammps_version": int(result.lammps_version),
            "wall_time": float(wall_time),
            "date": date,
            "thermo_columns": columns,
        }
        arrays: dict[str, Any] = {
            name: np.asarray(getattr(result, name), dtype=np.float64) for name in _ARRAYS
        }
        arrays["thermo"] = thermo.reshape(-1, len(columns))
        arrays["metadata"] = np.array(json.dumps(meta, sort_keys=True))

        self.runs_dir.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.runs_dir, prefix=f".{key}.", suffix=_TMP_SUFFIX)
        try:
            with os.fdopen(fd, "wb") as fh:
                os.fchmod(fh.fileno(), 0o644)
                np.savez_compressed(fh, **arrays)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path(key))
        except BaseException:
            with suppress(FileNotFoundError):
                os.unlink(tmp)
            raise
        _fsync_dir(self.runs_dir)
        line = {"key": key, "wall_time": float(wall_time), "date": date, "pid": os.getpid()}
        with open(self.journal, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(line, sort_keys=True) + "\n")
        return key

    def _read(self, key: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        path = self.path(key)
        if not path.is_file():
            raise KeyError(f"no stored run {key} in {self.runs_dir}")
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
        meta = json.loads(str(arrays.pop("metadata")))
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path}: run file format {meta.get('format')!r}, expected {FORMAT}")
        if meta["key"] != key or scene_key(ChainScene.from_dict(meta["scene"])) != key:
            raise ValueError(f"{path}: holds the run of another scene (key {meta['key']})")
        return meta, arrays

    def metadata(self, key: str) -> dict[str, Any]:
        """Metadata of the run ``key``: scene, versions, wall time, date, thermo columns.

        Raises
        ------
        KeyError
            If the run is not stored.
        """
        return self._read(key)[0]

    def load(self, key: str) -> ChainResult:
        """The stored run ``key`` as a :class:`~granwave.driver.ChainResult`.

        Raises
        ------
        KeyError
            If the run is not stored.
        ValueError
            If the file is of another format or holds the run of another scene.
        """
        meta, arrays = self._read(key)
        columns: list[str] = meta["thermo_columns"]
        thermo = {c: arrays["thermo"][:, j].tolist() for j, c in enumerate(columns)}
        return ChainResult(
            scene=ChainScene.from_dict(meta["scene"]),
            times=arrays["times"],
            forces=arrays["forces"],
            dissipated=arrays["dissipated"],
            contact_x=arrays["contact_x"],
            thermo=thermo,
            lammps_version=int(meta["lammps_version"]),
        )

    @contextmanager
    def _locked(self) -> Iterator[None]:
        """Hold the directory's lock (released by the OS if the process dies)."""
        self.directory.mkdir(parents=True, exist_ok=True)
        with open(self.directory / ".lock", "a") as fh:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise RuntimeError(f"another sweep is running in {self.directory}") from None
            try:
                yield
            finally:
                fcntl.flock(fh.fileno(), fcntl.LOCK_UN)

    def _clean(self) -> None:
        """Remove the temporary files and scratch directories of interrupted runs."""
        if self.runs_dir.is_dir():
            for p in self.runs_dir.iterdir():
                if p.name.startswith(".") and p.name.endswith(_TMP_SUFFIX):
                    p.unlink()
        shutil.rmtree(self.scratch_dir, ignore_errors=True)

    def _discard_scratch(self, key: str) -> None:
        shutil.rmtree(self.scratch(key), ignore_errors=True)
        with suppress(OSError):     # not empty: another run's scratch is still there
            self.scratch_dir.rmdir()


def _run_one(scene: ChainScene, workdir: str) -> tuple[ChainResult, float]:
    """Run one scene in a fresh scratch directory; return it with its wall time (s)."""
    shutil.rmtree(workdir, ignore_errors=True)
    start = time.perf_counter()
    result = driver.run_scene(scene, workdir)
    return result, time.perf_counter() - start


def _validate(scenes: Sequence[object]) -> list[str]:
    """Keys of the scenes, after checking that they are distinct runnable ChainScenes."""
    keys: list[str] = []
    first: dict[str, int] = {}
    duplicates: list[str] = []
    for i, scene in enumerate(scenes):
        if not isinstance(scene, ChainScene):
            raise TypeError(f"scene {i} is a {type(scene).__name__}, not a ChainScene")
        if scene.sample_every < 1:
            raise ValueError(f"scene {i} has sample_every = {scene.sample_every}: a sweep "
                             "stores per-contact samples, so it must be >= 1")
        key = scene_key(scene)
        if key in first:
            duplicates.append(f"{first[key]} and {i}")
        else:
            first[key] = i
        keys.append(key)
    if duplicates:
        raise ValueError("duplicate scenes in one sweep (positions "
                         + ", ".join(duplicates) + "): give each scene once")
    return keys


def run_sweep(
    scenes: Iterable[ChainScene],
    directory: str | Path,
    workers: int = 1,
    progress: bool = True,
) -> list[str]:
    """Run every scene not yet stored in ``directory`` and store each as soon as it finishes.

    All scenes are checked before any run starts: each must be a :class:`ChainScene` with
    ``sample_every >= 1``, and no scene may be given twice (a duplicate raises rather than
    being dropped, as it usually means two entries of a parameter list collapsed into one).
    Runs already stored are skipped, so calling this again after an interruption only runs
    what is missing. Only one sweep may work in a directory at a time.

    Parameters
    ----------
    scenes : iterable of ChainScene
        The runs.
    directory : str or Path
        The sweep directory (see :class:`Sweep`); created if needed.
    workers : int
        1: run in this process, one after the other. More: run in that many worker processes
        (started with ``spawn``, so each has its own LAMMPS and MPI); results do not depend on
        it.
    progress : bool
        Show a progress bar over the runs (only on a terminal).

    Returns
    -------
    list of str
        The key of each scene, in input order (``Sweep(directory).load(key)`` reads it back).

    Raises
    ------
    TypeError
        If an entry is not a ChainScene.
    ValueError
        If scenes repeat, a scene has ``sample_every < 1`` or ``workers < 1``.
    RuntimeError
        If another sweep holds the directory, or a run failed (the other runs are stored
        first; running again retries only the missing ones).
    """
    scenes = list(scenes)
    keys = _validate(scenes)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    sweep = Sweep(directory)
    with sweep._locked():
        sweep._clean()
        done = sweep.done_keys()
        todo = [(k, s) for k, s in zip(keys, scenes, strict=True) if k not in done]
        show = progress and sys.stderr.isatty()
        with tqdm(total=len(scenes), initial=len(scenes) - len(todo), unit="run", desc="sweep",
                  disable=not show) as bar:
            if workers == 1:
                for key, scene in todo:
                    try:
                        result, wall = _run_one(scene, str(sweep.scratch(key)))
                    except Exception as exc:
                        raise RuntimeError(f"run {key} failed: {scene}") from exc
                    sweep.store(result, wall)
                    sweep._discard_scratch(key)
                    bar.update()
            elif todo:
                _run_pool(sweep, todo, min(workers, len(todo)), bar)
    return keys


def _run_pool(sweep: Sweep, todo: list[tuple[str, ChainScene]], workers: int,
              bar: tqdm) -> None:
    """Run ``todo`` in worker processes, storing each run in this process as it finishes."""
    context = multiprocessing.get_context("spawn")
    failure: tuple[str, ChainScene, BaseException] | None = None
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures: dict[Future[tuple[ChainResult, float]], tuple[str, ChainScene]] = {
            pool.submit(_run_one, scene, str(sweep.scratch(key))): (key, scene)
            for key, scene in todo
        }
        try:
            for future in as_completed(futures):
                key, scene = futures[future]
                if future.cancelled():
                    continue
                exc = future.exception()
                if exc is not None:
                    if failure is None:
                        failure = (key, scene, exc)
                        for other in futures:       # finish the running ones, start no more
                            other.cancel()
                    continue
                result, wall = future.result()
                sweep.store(result, wall)
                sweep._discard_scratch(key)
                bar.update()
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    if failure is not None:
        key, scene, exc = failure
        raise RuntimeError(f"run {key} failed: {scene}") from exc


def table1_scenes(
    n_beads: int = 100,
    t_end: float = 200e-6,
    printed: bool = False,
    **overrides: Any,
) -> list[ChainScene]:
    """The 10 loads of the paper's Table 1 as chain scenes, row by row.

    Each scene is given its impulse ``I`` and amplitude ``P``, with the duration
    ``T = pi I / (2 P)`` that makes them agree.

    Parameters
    ----------
    n_beads : int
        Beads in the chain.
    t_end : float
        Simulated time (s).
    printed : bool
        Use the impulses as printed (0.127, 0.0637 and 0.0127 N s) instead of the values
        0.4/pi, 0.2/pi and 0.04/pi N s they round, which give the round durations of the text
        (e.g. P = 20 kN for T = 10 us); they differ by 0.25 %, 0.06 % and 0.25 %.
    **overrides
        Any other :class:`ChainScene` parameter (model, material, dt, ...), for every scene;
        not ``P``, ``T`` or ``impulse``, which the table sets.

    Returns
    -------
    list of ChainScene
        I = 0.127 N s with P = 2e5, 2e4, 1e4, 2e3 N; I = 0.0637 N s with P = 5e5, 1e5, 1e4,
        5e3 N; I = 0.0127 N s with P = 2e4, 2e3 N.
    """
    fixed = {"P", "T", "impulse"} & set(overrides)
    if fixed:
        raise ValueError(f"Table 1 sets the load: cannot override {sorted(fixed)}")
    scenes = []
    for shown, exact, amplitudes in TABLE1:
        impulse = shown if printed else exact
        for P in amplitudes:
            T = math.pi * impulse / (2.0 * P)
            scenes.append(ChainScene(n_beads=n_beads, t_end=t_end, P=P, T=T, impulse=impulse,
                                     **overrides))
    return scenes

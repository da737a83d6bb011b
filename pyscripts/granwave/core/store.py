"""The sweep store: many scenes, each run once, each finished run stored atomically as one file.

A sweep lives in a directory::

    <directory>/
        runs/<key>.npz      one finished run: its arrays and a JSON metadata string
        scratch/<key>/      LAMMPS log and dump of a run in progress (removed once stored)
        journal.jsonl       one line per stored run: key, wall time, date, process id
        .lock               held by the :func:`run_sweep` working on the directory

The key of a run is a hash of what decides its result (:func:`scene_key`): the physical run
(the scene's :meth:`key_data`: one run, one key, however its load was spelled), the code that
computes it (a digest of the installed plugin ``granwaveplugin.so`` and of the scene's LAMMPS
input, :func:`granwave.core.plugin.code_digests`) and the layout of the run file
(:data:`FORMAT`). A run stored by another plugin build or another ``chain.in`` therefore has
another key: it is recomputed, never reused. A scene already stored by this code is never run
again: a sweep that was interrupted (even by SIGKILL) is resumed by calling
:func:`run_sweep` again with the same scenes. A run file appears only once it is complete
(written to a temporary file in ``runs/`` and renamed); temporary files and scratch
directories left by an interrupted sweep are removed when the next one starts.

The granwave and LAMMPS versions and the code digests are also recorded in the metadata of
each run, and checked on load.

What a sweep stores is given by a :class:`SceneKind` (e.g. :data:`granwave.chain.sweep.CHAIN`):
the scene class, the result class (``to_arrays`` / ``from_arrays``), the function that runs a
scene and the name of its LAMMPS input.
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
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import granwave
from granwave.core.plugin import code_digests

# version of the layout of a run file (bumped if the arrays or metadata change meaning)
FORMAT = 2

_KEY_RE = re.compile(r"[0-9a-f]{16}")
_TMP_SUFFIX = ".tmp"


@dataclass(frozen=True)
class SceneKind:
    """What the store needs to know of one kind of scene.

    Attributes
    ----------
    name : str
        Name of the kind (``"chain"``), part of every key.
    scene_type : type
        The scene class: instances have ``to_dict()`` and ``key_data()`` (plain data), the
        class has ``from_dict()``.
    result_type : type
        The result class: instances have ``scene``, ``thermo`` (columns by name),
        ``lammps_version`` and ``to_arrays()`` (a dict of float arrays), the class has
        ``from_arrays(scene, arrays, thermo, lammps_version)``.
    run : callable
        ``run(scene, workdir)``: runs one scene in-process, returns its result (a module-level
        function, so that worker processes can be given it).
    input_name : str
        The scene's LAMMPS input under ``inputs/``, whose content is part of the key.
    """

    name: str
    scene_type: type
    result_type: type
    run: Callable[[Any, str], Any]
    input_name: str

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


def key_fields(scene: Any, kind: SceneKind) -> dict[str, Any]:
    """Everything the key of ``scene`` is computed from (stored in each run's metadata)."""
    return {"format": FORMAT, "kind": kind.name, "scene": scene.key_data(),
            "code": code_digests(kind.input_name)}


def scene_key(scene: Any, kind: SceneKind) -> str:
    """Stable key of a run: the first 16 hex digits of the sha256 of :func:`key_fields`.

    Equal physical runs have equal keys (numbers are compared by value, so ``P=20000`` and
    ``P=20000.0`` share a key, and so do a load given as P or as its impulse); any changed
    parameter, plugin build or LAMMPS input changes the key.

    Parameters
    ----------
    scene : scene of ``kind``
        The scene.
    kind : SceneKind
        Its kind.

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
        text = json.dumps(_canonical(key_fields(scene, kind)), sort_keys=True,
                          separators=(",", ":"), allow_nan=False)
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
    kind : SceneKind
        The kind of scene it stores.
    """

    def __init__(self, directory: str | Path, kind: SceneKind) -> None:
        self.directory = Path(directory)
        self.kind = kind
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

    def store(self, result: Any, wall_time: float) -> str:
        """Store a finished run atomically as ``runs/<key>.npz`` (replacing any earlier one).

        The file holds the result's arrays (``to_arrays()``), ``thermo`` (rows of thermo
        output, columns named in the metadata) and ``metadata``, a JSON string with the scene
        dict, the key's fields (:func:`key_fields`), the granwave and LAMMPS versions, the wall
        time and the date. It is written to a temporary file in ``runs/`` and renamed, so it either
        exists complete or not at all. A line is then appended to ``journal.jsonl``.

        Parameters
        ----------
        result : result of the sweep's kind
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
        key = scene_key(result.scene, self.kind)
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
            "key_fields": key_fields(result.scene, self.kind),
            "granwave_version": granwave.__version__,
            "lammps_version": int(result.lammps_version),
            "wall_time": float(wall_time),
            "date": date,
            "thermo_columns": columns,
        }
        arrays: dict[str, Any] = dict(result.to_arrays())
        if {"thermo", "metadata"} & set(arrays):
            raise ValueError("a result's arrays may not be named 'thermo' or 'metadata'")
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
        scene = self.kind.scene_type.from_dict(meta["scene"])
        if meta["key"] != key or scene_key(scene, self.kind) != key:
            raise ValueError(f"{path}: holds the run of another scene or code "
                             f"(key {meta['key']}, stored for {meta.get('key_fields')})")
        return meta, arrays

    def metadata(self, key: str) -> dict[str, Any]:
        """Metadata of the run ``key``: scene, versions, wall time, date, thermo columns.

        Raises
        ------
        KeyError
            If the run is not stored.
        """
        return self._read(key)[0]

    def load(self, key: str) -> Any:
        """The stored run ``key`` as a result of the sweep's kind.

        Raises
        ------
        KeyError
            If the run is not stored.
        ValueError
            If the file is of another format or holds the run of another scene.
        """
        meta, arrays = self._read(key)
        columns: list[str] = meta["thermo_columns"]
        table = arrays.pop("thermo")
        thermo = {c: table[:, j].tolist() for j, c in enumerate(columns)}
        scene = self.kind.scene_type.from_dict(meta["scene"])
        return self.kind.result_type.from_arrays(scene, arrays, thermo,
                                                 int(meta["lammps_version"]))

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


def _run_one(kind: SceneKind, scene: Any, workdir: str) -> tuple[Any, float]:
    """Run one scene in a fresh scratch directory; return it with its wall time (s)."""
    shutil.rmtree(workdir, ignore_errors=True)
    start = time.perf_counter()
    result = kind.run(scene, workdir)
    return result, time.perf_counter() - start


def _validate(scenes: Sequence[object], kind: SceneKind) -> list[str]:
    """Keys of the scenes, after checking that they are distinct runnable scenes of ``kind``."""
    keys: list[str] = []
    first: dict[str, int] = {}
    duplicates: list[str] = []
    for i, scene in enumerate(scenes):
        if not isinstance(scene, kind.scene_type):
            raise TypeError(f"scene {i} is a {type(scene).__name__}, "
                            f"not a {kind.scene_type.__name__}")
        if scene.sample_every < 1:
            raise ValueError(f"scene {i} has sample_every = {scene.sample_every}: a sweep "
                             "stores per-contact samples, so it must be >= 1")
        key = scene_key(scene, kind)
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
    scenes: Iterable[Any],
    directory: str | Path,
    kind: SceneKind,
    workers: int = 1,
    progress: bool = True,
) -> list[str]:
    """Run every scene not yet stored in ``directory`` and store each as soon as it finishes.

    All scenes are checked before any run starts: each must be a scene of ``kind`` with
    ``sample_every >= 1``, and no scene may be given twice (a duplicate raises rather than
    being dropped, as it usually means two entries of a parameter list collapsed into one).
    Runs already stored are skipped, so calling this again after an interruption only runs
    what is missing. Only one sweep may work in a directory at a time.

    Parameters
    ----------
    scenes : iterable of scenes of ``kind``
        The runs.
    directory : str or Path
        The sweep directory (see :class:`Sweep`); created if needed.
    kind : SceneKind
        The kind of the scenes (e.g. :data:`granwave.chain.sweep.CHAIN`).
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
        If an entry is not a scene of ``kind``.
    ValueError
        If scenes repeat, a scene has ``sample_every < 1`` or ``workers < 1``.
    RuntimeError
        If another sweep holds the directory, or a run failed (the other runs are stored
        first; running again retries only the missing ones).
    """
    scenes = list(scenes)
    keys = _validate(scenes, kind)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    sweep = Sweep(directory, kind)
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
                        result, wall = _run_one(kind, scene, str(sweep.scratch(key)))
                    except Exception as exc:
                        raise RuntimeError(f"run {key} failed: {scene}") from exc
                    sweep.store(result, wall)
                    sweep._discard_scratch(key)
                    bar.update()
            elif todo:
                _run_pool(sweep, todo, min(workers, len(todo)), bar)
    return keys


def _run_pool(sweep: Sweep, todo: list[tuple[str, Any]], workers: int,
              bar: tqdm) -> None:
    """Run ``todo`` in worker processes, storing each run in this process as it finishes."""
    context = multiprocessing.get_context("spawn")
    failure: tuple[str, Any, BaseException] | None = None
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures: dict[Future[tuple[Any, float]], tuple[str, Any]] = {
            pool.submit(_run_one, sweep.kind, scene, str(sweep.scratch(key))): (key, scene)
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

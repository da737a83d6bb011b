"""The C API of libgranwave_law beyond the law itself: the names of models and options (one
list in contact_law.h, also parsed by pair gran/ep) and the build id."""

from __future__ import annotations

import ctypes
import hashlib
import re
import subprocess
import sys

import pytest

from granwave.core.plugin import LAW_LIBRARY, library_path
from tests.conftest import ROOT


@pytest.fixture(scope="module")
def lib() -> ctypes.CDLL:
    lib = ctypes.CDLL(library_path(LAW_LIBRARY))
    for kind in ("model", "pag_form", "thornton_pressure"):
        getattr(lib, f"gw_{kind}_count").restype = ctypes.c_int
        getattr(lib, f"gw_{kind}_name").argtypes = [ctypes.c_int]
        getattr(lib, f"gw_{kind}_name").restype = ctypes.c_char_p
    lib.gw_build_id.restype = ctypes.c_char_p
    return lib


def names(lib: ctypes.CDLL, kind: str) -> list[str]:
    count = getattr(lib, f"gw_{kind}_count")()
    name = getattr(lib, f"gw_{kind}_name")
    assert name(-1) is None and name(count) is None  # out of range: NULL, not garbage
    return [name(k).decode() for k in range(count)]


def test_names_in_index_order(lib: ctypes.CDLL) -> None:
    """Index k of each list is the value of gw_law's field (and of the C++ enum)."""
    assert names(lib, "model") == ["pag", "thornton", "hertz"]
    assert names(lib, "pag_form") == ["printed", "continuous"]
    assert names(lib, "thornton_pressure") == ["p_y", "sigma_y"]


def expected_build_id() -> str:
    """The recipe of CMakeLists.txt: SHA-256 of "lammps <version>" and "<path> <sha256>" of
    every listed source, one per line, in the order listed."""
    cmake = (ROOT / "CMakeLists.txt").read_text()
    paths: list[str] = []
    for var in ("GRANWAVE_PLUGIN_SOURCES", "GRANWAVE_LAW_SOURCES", "GRANWAVE_HEADERS"):
        block = re.search(rf"set\({var}\s+([^)]*)\)", cmake)
        assert block, var
        paths += block.group(1).split()
    version = subprocess.run(
        [sys.executable, str(ROOT / "cmake" / "locate_lammps.py")],
        capture_output=True, text=True, check=True,
    ).stdout.splitlines()[2]
    text = f"lammps {version}\n" + "".join(
        f"{p} {hashlib.sha256((ROOT / p).read_bytes()).hexdigest()}\n" for p in paths
    )
    return hashlib.sha256(text.encode()).hexdigest()


def test_build_id_is_the_sources_hash(lib: ctypes.CDLL) -> None:
    """The installed build's id is the hash of this checkout's sources (fails on a stale
    install: rebuild), and every file of pair_style/ is hashed."""
    cmake = (ROOT / "CMakeLists.txt").read_text()
    for path in sorted((ROOT / "pair_style").iterdir()):
        assert f"pair_style/{path.name}" in cmake, f"{path.name} is not in the build id"
    assert lib.gw_build_id().decode() == expected_build_id()

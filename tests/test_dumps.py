"""The per-atom dump reader, on a synthetic ``dump custom`` file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granwave.core.dumps import read_atoms

# two snapshots as LAMMPS writes them (unsorted ids in the first, as without dump_modify sort),
# then a third cut short
DUMP = """\
ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ss ff ff
-5.7150000000000003e-06 3.8105715003810006e-02
-9.5250000000000005e-03 9.5250000000000005e-03
-9.5250000000000005e-03 9.5250000000000005e-03
ITEM: ATOMS id x vx
2 0.0095250000009525007 0
1 0 0.10000000000000001
ITEM: TIMESTEP
10
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS pp ff ff
0 1
-1 1
-1 1
ITEM: ATOMS id x vx
1 1e-9 0.1
2 0.0095250000009525007 0
"""


def test_read_atoms(tmp_path: Path) -> None:
    """Step, boundary, box and columns are read as written, in file order, as float64."""
    path = tmp_path / "atoms.dump"
    path.write_text(DUMP)
    first, second = read_atoms(path)
    assert first.step == 0 and second.step == 10
    assert first.boundary == ("ss", "ff", "ff") and second.boundary == ("pp", "ff", "ff")
    # the bounds and positions round-trip exactly: %.17g text -> the same double
    assert first.box[0, 0] == -5.7150000000000003e-06
    assert first.box[0, 1] == 3.8105715003810006e-02
    assert np.array_equal(second.box, [[0, 1], [-1, 1], [-1, 1]])
    assert first.columns == ("id", "x", "vx")
    assert np.array_equal(first.column("id"), [2, 1])         # not sorted by the reader
    assert first.column("x")[0] == 0.0095250000009525007
    assert first.data.dtype == np.float64
    with pytest.raises(KeyError, match="columns are"):
        first.column("fx")


def test_read_atoms_rejects_other_files(tmp_path: Path) -> None:
    """A truncated snapshot or a dump local file is an error, not a short frame."""
    cut = tmp_path / "cut.dump"
    cut.write_text(DUMP + DUMP.splitlines(keepends=True)[0] + "20\nITEM: NUMBER OF ATOMS\n2\n"
                   "ITEM: BOX BOUNDS ss ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id x vx\n1 0 0\n")
    with pytest.raises(ValueError, match="truncated"):
        list(read_atoms(cut))
    local = tmp_path / "local.dump"
    local.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n0\n")
    with pytest.raises(ValueError, match="not a per-atom snapshot"):
        list(read_atoms(local))


@pytest.mark.parametrize("row, problem", [
    ("1 0", "has no 3 numbers on its row 2: '1 0'"),               # a number short
    ("1 0 0 7", "has no 3 numbers on its row 2: '1 0 0 7'"),       # one too many
    ("1 zero 0", "has no 3 numbers on its row 2: '1 zero 0'"),     # not a number
])
def test_rows_must_hold_their_numbers(tmp_path: Path, row: str, problem: str) -> None:
    """A row with too few or too many numbers, or something else, is named, not read into
    its neighbours (the parser would otherwise go on into the next row)."""
    bad = tmp_path / "bad.dump"
    bad.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ss ff ff\n"
                   f"0 1\n0 1\n0 1\nITEM: ATOMS id x vx\n2 0 0\n{row}\n3 1 1\n")
    with pytest.raises(ValueError, match=f"step 0 {problem}"):
        list(read_atoms(bad))


def test_numbers_parse_as_python_floats(tmp_path: Path) -> None:
    """Every number is the double float() makes of its text, bit for bit: random doubles at
    17 and 12 digits over 600 decades, and the texts LAMMPS writes for special values."""
    rng = np.random.default_rng(3)
    x = rng.standard_normal(30_000) * 10.0 ** rng.integers(-300, 300, 30_000)
    words = ([f"{v:.17g}" for v in x] + [f"{v:.12g}" for v in x]
             + ["0", "-0", "inf", "-inf", "nan", "5e-324", "1e-310", "1.7976931348623157e308",
                "0.1", "2.5", "+3"])
    words += ["0"] * (-len(words) % 3)
    rows = [" ".join(words[k:k + 3]) for k in range(0, len(words), 3)]
    path = tmp_path / "many.dump"
    path.write_text(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{len(rows)}\n"
                    "ITEM: BOX BOUNDS ss ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS a b c\n"
                    + "\n".join(rows))                  # the last row without its newline
    (frame,) = read_atoms(path)
    expected = np.array([float(w) for w in words]).reshape(-1, 3)
    assert frame.data.tobytes() == expected.tobytes()

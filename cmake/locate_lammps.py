"""Print the include directories of the installed lammps wheel and mpich, and
LAMMPS' version string, as three lines for CMake (without importing lammps)."""

import datetime
import importlib.metadata as md
import importlib.util
import os
import sys

spec = importlib.util.find_spec("lammps")
if spec is None or not spec.submodule_search_locations:
    sys.exit("granwave: the lammps wheel is not installed in this Python")
pkg = spec.submodule_search_locations[0]
include = os.path.join(pkg, "include", "lammps")
if not os.path.isfile(os.path.join(include, "pair.h")):
    sys.exit(f"granwave: no LAMMPS headers in {include}")

mpi = [f for f in md.files("mpich") or [] if str(f).endswith("include/mpi.h")]
if not mpi:
    sys.exit("granwave: mpich wheel without include/mpi.h")
mpi_include = os.path.dirname(os.path.realpath(mpi[0].locate()))

# wheel version 2025.7.22.x -> LAMMPS' own version string "22 Jul 2025"
year, month, day = md.version("lammps").split(".")[:3]
stamp = datetime.date(int(year), int(month), int(day))
print(include)
print(mpi_include)
print(f"{stamp.day} {stamp.strftime('%b')} {stamp.year}")

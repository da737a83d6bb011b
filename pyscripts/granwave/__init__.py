"""granwave: stress waves in elasto-plastic granular media on LAMMPS.

The package ships the LAMMPS plugin ``granwaveplugin.so`` (pair style ``gran/ep``), the same
contact law callable from Python (:mod:`granwave.law`) and helpers to run LAMMPS in-process
(:mod:`granwave.runtime`). Importing it has no side effects.
"""

__version__ = "0.1.0"

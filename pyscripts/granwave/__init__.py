"""granwave: stress waves in elasto-plastic granular media on LAMMPS.

The package ships the LAMMPS plugin ``granwaveplugin.so`` (pair style ``gran/ep``, fix
``halfsine``) and its LAMMPS inputs. Its parts:

- :mod:`granwave.core`: what every scene shares (the contact law from Python, materials, the
  LAMMPS runtime, dump and log readers, per-contact results, streaming analysis, fits, the sweep
  store, the time-step rule);
- :mod:`granwave.chain`: the 1-D bead chain hit by a half-sine pulse;
- :mod:`granwave.paper2013`: Pal, Awasthi & Geubelle (2013): constants, Table 1, wave laws and
  the reproduction;
- :mod:`granwave.figures`: plots;
- :mod:`granwave.cli`: the ``granwave`` command.

Importing it has no side effects; docs/architecture.md shows how the parts fit together.
"""

__version__ = "0.1.0"

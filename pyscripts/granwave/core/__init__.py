"""The scene-independent core of granwave.

Modules: :mod:`~granwave.core.plugin` (where the compiled files are; the ``lammps.plugins``
entry point), :mod:`~granwave.core.law` (the C++ contact law through ctypes),
:mod:`~granwave.core.material` (materials, bead masses, R* and the law of a material),
:mod:`~granwave.core.runtime` (LAMMPS in-process: start, run an input in chunks, pass on
warnings), :mod:`~granwave.core.dumps` and :mod:`~granwave.core.logs` (the one dump reader and
the one log reader), :mod:`~granwave.core.contacts` (per-contact results),
:mod:`~granwave.core.streaming` (frame-by-frame analysis of dumps), :mod:`~granwave.core.fits`,
:mod:`~granwave.core.store` (the sweep store), :mod:`~granwave.core.timestep` (the
automatic time step), :mod:`~granwave.core.adaptive` (the adaptive step's settings) and
:mod:`~granwave.core.scene` (what the scene classes share). Nothing here imports a scene;
importing this package has no side effects.
"""

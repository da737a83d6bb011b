"""Location of the compiled granwave libraries.

:func:`plugin_dir` is the ``lammps.plugins`` entry point: the ``lmp`` console script and
``import lammps`` call it and put the returned directory on ``LAMMPS_PLUGIN_PATH``, so that
LAMMPS loads ``granwaveplugin.so`` at start-up. It must stay cheap and side-effect free.
"""

from __future__ import annotations

import os

import granwave

PLUGIN_NAME = "granwaveplugin.so"
LAW_LIBRARY = "libgranwave_law.so"


def plugin_dir() -> str:
    """Return the directory that holds ``granwaveplugin.so``.

    Searches every entry of the package ``__path__`` (an editable install keeps the sources
    and the compiled files in different places).

    Returns
    -------
    str
        Absolute directory path.

    Raises
    ------
    FileNotFoundError
        If the package was installed without its compiled plugin.
    """
    for base in granwave.__path__:
        candidate = os.path.join(base, "lib")
        if os.path.isfile(os.path.join(candidate, PLUGIN_NAME)):
            return os.path.abspath(candidate)
    raise FileNotFoundError(
        f"{PLUGIN_NAME} not found under {list(granwave.__path__)}; reinstall with 'pip install .'"
    )


def input_path(name: str) -> str:
    """Return the installed copy of one of the repository's LAMMPS inputs.

    Parameters
    ----------
    name : str
        File name under ``inputs/``, e.g. ``"chain.in"``.

    Raises
    ------
    FileNotFoundError
        If the package holds no such input.
    """
    for base in granwave.__path__:
        candidate = os.path.join(base, "inputs", name)
        if os.path.isfile(candidate):
            return os.path.abspath(candidate)
    raise FileNotFoundError(f"no LAMMPS input {name!r} installed with granwave")


def library_path(name: str) -> str:
    """Return the absolute path of one compiled granwave library.

    Parameters
    ----------
    name : str
        File name, e.g. ``PLUGIN_NAME`` or ``LAW_LIBRARY``.
    """
    return os.path.join(plugin_dir(), name)

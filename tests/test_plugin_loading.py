"""The plugin is found automatically by lmp, by ``from lammps import lammps`` and by the driver."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from granwave.core.plugin import LAW_LIBRARY, PLUGIN_NAME, input_path, mpi_library, plugin_dir
from granwave.core.runtime import new_lammps
from tests.conftest import REPO_INPUTS, run_lmp


def test_installed_files() -> None:
    """The wheel carries the plugin, the law library and the inputs of this checkout."""
    lib = Path(plugin_dir())
    assert (lib / PLUGIN_NAME).is_file()
    assert (lib / LAW_LIBRARY).is_file()
    # the installed inputs are the repository's, byte for byte (tests, benchmarks and the
    # driver run the installed copies, so an out-of-date install must fail here)
    names = sorted(p.name for p in REPO_INPUTS.glob("*.in"))
    assert {"chain.in", "two_bead.in"} <= set(names)
    for name in names:
        assert Path(input_path(name)).read_bytes() == (REPO_INPUTS / name).read_bytes(), (
            f"installed {name} differs from inputs/{name}: reinstall (pip install .)")


def test_lmp_lists_plugin(tmp_path: Path) -> None:
    """The lmp console script loads granwaveplugin.so through the lammps.plugins entry point."""
    script = tmp_path / "list.in"
    script.write_text("plugin list\n")
    proc = run_lmp(script, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "pair style plugin gran/ep" in proc.stdout
    assert "fix style plugin GRAN_EP_HISTORY" in proc.stdout


def test_python_module_finds_plugin() -> None:
    """Plain ``from lammps import lammps`` finds the plugin (libmpi on LD_LIBRARY_PATH, as the
    wheel itself needs; granwave.core.runtime.new_lammps does that for you)."""
    env = dict(os.environ, LD_LIBRARY_PATH=os.path.dirname(mpi_library()))
    code = (
        "from lammps import lammps\n"
        "l = lammps(cmdargs=['-log', 'none', '-screen', 'none'])\n"
        "print(l.has_style('pair', 'gran/ep'))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "True"


def test_new_lammps_has_style() -> None:
    """granwave.core.runtime.new_lammps works without any environment set-up."""
    lmp = new_lammps()
    try:
        assert lmp.has_style("pair", "gran/ep")
    finally:
        lmp.close()

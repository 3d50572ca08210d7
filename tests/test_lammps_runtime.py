"""`import epd` then a LAMMPS instance works with no environment variable set by hand."""

import os
import subprocess
import sys


def test_lammps_instance_in_a_clean_environment():
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "LD_PRELOAD")}
    code = ("import epd.lammps_runtime as r; lmp = r.new_lammps(); "
            "lmp.commands_string('units micro\\nregion b block 0 1 0 1 0 1\\ncreate_box 1 b'); "
            "print(lmp.version(), lmp.get_natoms(), lmp.has_package('GRANULAR'), lmp.has_package('BROWNIAN'))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    version, natoms, gran, brown = out.stdout.split()
    assert int(version) == 20250722 and int(natoms) == 0 and gran == "True" and brown == "True"

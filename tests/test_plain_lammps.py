"""A shipped deck runs in plain LAMMPS (the wheel's ``lmp`` executable, no Python callback) and its
tables pass LAMMPS's own -dE/dr consistency check (no warnings in the log)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from epd.deck import build_deck
from epd.lammps_runtime import venv_lib_dir
from epd.scene import load_scene
from epd.tables import consistent_force

LMP = Path(sys.executable).parent / "lmp"


def lammps_flags(r, e, f):
    """Interior knots LAMMPS flags (pair_table.cpp read_table): force above or below both secants."""
    fl = -(e[1:-1] - e[:-2]) / (r[1:-1] - r[:-2])
    fr = -(e[2:] - e[1:-1]) / (r[2:] - r[1:-1])
    fi = f[1:-1]
    return int(np.sum(((fi < fl) & (fi < fr)) | ((fi > fl) & (fi > fr))))


def test_consistent_force_moves_only_round_off_and_extrema():
    # a force held constant (linear energy: round-off in the secants), then a smooth force whose
    # maximum sits on a knot (both secants below it)
    r = np.sqrt(np.linspace(0.81, 1.21, 801))
    r0, rm = r[200], r[600]
    f = np.where(r < r0, 0.7318, 0.7318 + 0.3 * (rm - r0) ** 2 - 0.3 * (r - rm) ** 2)
    e = 12.345 + 0.7318 * (r0 - r) - np.where(r < r0, 0.0, 0.3 * (rm - r0) ** 2 * (r - r0)
                                              - 0.1 * ((r - rm) ** 3 - (r0 - rm) ** 3))
    assert lammps_flags(r[:200], e[:200], f[:200]) > 10 and lammps_flags(r[590:610], e[590:610], f[590:610]) == 1
    g = consistent_force(r, e, f)
    assert lammps_flags(r, e, g) == 0
    assert np.max(np.abs(g - f) / np.abs(f)) < 1e-3
    # a force that does not match its energy is left alone (LAMMPS should warn about it)
    bad = f.copy()
    bad[400] *= 1.01  # 1 %: beyond CONSISTENCY_MAX_REL
    assert consistent_force(r, e, bad)[400] == bad[400]


@pytest.mark.skipif(not LMP.is_file(), reason="no lmp executable in the environment")
def test_shipped_default_deck_runs_in_plain_lammps(repo_root, tmp_path):
    deck = build_deck(load_scene("default"))
    deck.write(tmp_path)
    text = (tmp_path / "in.lammps").read_text()
    assert text == (repo_root / "lammps_inputs" / "default" / "in.lammps").read_text()  # the shipped deck
    assert "fix epd_callback all external" in text
    short = re.sub(r"^run \$\{n_steps\}$", "run 400", text, flags=re.M)
    assert short != text
    (tmp_path / "in.lammps").write_text(short)
    env = {**os.environ, "LD_LIBRARY_PATH": f"{venv_lib_dir()}:{os.environ.get('LD_LIBRARY_PATH', '')}"}
    res = subprocess.run([str(LMP), "-in", "in.lammps", "-screen", "none"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    log = (tmp_path / "log.lammps").read_text()
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:] + log[-2000:]
    assert "Total wall time" in log and "ERROR" not in log
    assert "Loop time of" in log and "400 steps" in log
    # states frozen, and the log says so (printed by the guarded fix line)
    assert re.search(r"^epd: no Python callback .* stay frozen at their initial values$", log, flags=re.M)
    assert "inconsistent with -dE/dr" not in log
    assert (tmp_path / "dump.lammpstrj").stat().st_size > 0

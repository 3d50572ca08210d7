"""The table files make real LAMMPS apply exactly the force the writer promises."""

import numpy as np
import pytest

from epd.lammps_runtime import new_lammps
from epd.physics.dlvo import dlvo_energy, dlvo_force
from epd.tables import PairSpec, table_file_text, tabulate_pairs

pytestmark = pytest.mark.lammps

# Tables are unit-agnostic: here lengths in nm and energies in kT, run in LAMMPS `units lj`.
A_NM = 420.0
KT = 1.380649e-23 * 298


def _spec(debye_nm, key):
    k = 1e9 / debye_nm

    def force(r_nm):
        return dlvo_force((r_nm - 2 * A_NM) * 1e-9, 420e-9, 420e-9, 0.035, 0.035, k) * 1e-9 / KT

    def energy(r_nm):
        return dlvo_energy((r_nm - 2 * A_NM) * 1e-9, 420e-9, 420e-9, 0.035, 0.035, k) / KT

    return PairSpec(key, force, energy, r_inner=2 * A_NM - 5, r_cut=2 * A_NM + 300, r_split=2 * A_NM + 20,
                    force_floor=1.0 / debye_nm, r_kink=2 * A_NM + 0.4)


def test_lammps_force_equals_writer_emulation_and_analytic(tmp_path):
    specs = [_spec(10.0, "D10"), _spec(2.7, "D2p7")]
    tabs, (n_near, n_far) = tabulate_pairs(specs, rel_tol=1e-3)
    (tmp_path / "near.table").write_text(table_file_text(tabs, 0))
    (tmp_path / "far.table").write_text(table_file_text(tabs, 1))
    lmp = new_lammps()
    lmp.commands_string(f"""
        units lj
        atom_style atomic
        boundary f f f
        region box block -2000 2000 -2000 2000 -2000 2000
        create_box 2 box
        create_atoms 1 single 0 0 0
        create_atoms 2 single 850 0 0
        mass * 1
        pair_style hybrid/overlay table linear {n_near} table linear {n_far}
        pair_coeff 1 1 none
        pair_coeff 2 2 none
        pair_coeff 1 2 table 1 {tmp_path}/near.table D10 {tabs[0].segments[0].r_cut}
        pair_coeff 1 2 table 2 {tmp_path}/far.table D10 {tabs[0].segments[1].r_cut}
        neighbor 10 bin
    """)
    rng = np.random.default_rng(3)
    seps = np.concatenate([[2 * A_NM - 2, 2 * A_NM + 0.4, 2 * A_NM + 1], rng.uniform(2 * A_NM - 4, 2 * A_NM + 290, 30)])
    for r in seps:
        lmp.command(f"set atom 2 x {r}")
        lmp.command("run 0 post no")
        f = lmp.numpy.extract_atom("f")
        f_lammps = float(f[1, 0])  # on atom 2, along +x: positive = repulsive
        _, f_emul = tabs[0].interpolate(np.array([r]))
        f_exact = float(specs[0].force(np.array([r]))[0])
        assert f_lammps == pytest.approx(float(f_emul[0]), rel=1e-9, abs=1e-12)
        assert abs(f_lammps - f_exact) <= 1e-3 * max(abs(f_exact), specs[0].force_floor)
    lmp.close()

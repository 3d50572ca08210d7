"""What table accuracy costs: points, file size, generation time and LAMMPS speed.

Run: .venv/bin/python benchmarks/bench_tables.py [--tiny] [--out DIR]   (or `make bench`)
Prints one row per requested force tolerance, all measured side by side in one run.
The LAMMPS part runs 2D Brownian dynamics of N particles on a lattice with only the table
pair style (units lj, lengths in nm, energies in kT), so differences come from the table.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import _common as C

from epd.lammps_runtime import new_lammps
from epd.physics.dlvo import dlvo_energy, dlvo_force
from epd.tables import PairSpec, table_file_text, tabulate_pairs

KT = 1.380649e-23 * 298
A_NM = 420.0


def spec(debye_nm):
    k = 1e9 / debye_nm
    return PairSpec("DLVO",
                    lambda r: dlvo_force((r - 2 * A_NM) * 1e-9, 420e-9, 420e-9, 0.035, 0.035, k) * 1e-9 / KT,
                    lambda r: dlvo_energy((r - 2 * A_NM) * 1e-9, 420e-9, 420e-9, 0.035, 0.035, k) / KT,
                    r_inner=2 * A_NM - 5, r_cut=2 * A_NM + 300, r_split=2 * A_NM + 20,
                    force_floor=1.0 / debye_nm, r_kink=2 * A_NM + 0.4)


def lammps_speed(folder: Path, n_near: int, n_far: int, r_cuts, n_side=40, steps=2000) -> float:
    lmp = new_lammps()
    spacing = 2 * A_NM + 60
    lmp.commands_string(f"""
        units lj
        dimension 2
        atom_style atomic
        boundary p p p
        lattice sq {1.0 / spacing**2}  # units lj: the argument is a reduced density
        region box block 0 {n_side} 0 {n_side} -0.5 0.5
        create_box 1 box
        create_atoms 1 box
        mass * 1
        pair_style hybrid/overlay table linear {n_near} table linear {n_far}
        pair_coeff 1 1 table 1 {folder}/near.table DLVO {r_cuts[0]}
        pair_coeff 1 1 table 2 {folder}/far.table DLVO {r_cuts[1]}
        neighbor 30 bin
        fix bd all brownian 1.0 12345 gamma_t 1000.0
        timestep 0.01
        run 100
    """)
    t = time.perf_counter()
    lmp.command(f"run {steps}")
    dt = time.perf_counter() - t
    natoms = lmp.get_natoms()
    lmp.close()
    return natoms * steps / dt


def main(argv=None):
    args = C.parser(__doc__).parse_args(argv)
    cases = [(10.0, 1e-2)] if args.tiny else [(d, t) for d in (10.0, 2.7) for t in (1e-2, 1e-3, 1e-4)]
    n_side, steps = (10, 100) if args.tiny else (40, 2000)
    rows = []
    print(f"{'debye nm':>8} {'tol':>7} {'N near':>7} {'N far':>6} {'worst err':>9} {'KiB/table':>9} "
          f"{'gen s':>6} {'atom-steps/s':>13}")
    for debye, tol in cases:
        t0 = time.perf_counter()
        (tab,), (nn, nf) = tabulate_pairs([spec(debye)], rel_tol=tol, n_max=400_001)
        near, far = table_file_text([tab], 0), table_file_text([tab], 1)
        gen = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as d:
            Path(d, "near.table").write_text(near)
            Path(d, "far.table").write_text(far)
            speed = lammps_speed(Path(d), nn, nf, [s.r_cut for s in tab.segments], n_side, steps)
        rows.append({"debye_nm": debye, "tolerance": tol, "n_near": nn, "n_far": nf,
                     "worst_rel_error": tab.max_rel_force_error, "KiB": (len(near) + len(far)) / 1024,
                     "generation_s": gen, "atom_steps_per_s": speed})
        print(f"{debye:8.1f} {tol:7.0e} {nn:7d} {nf:6d} {tab.max_rel_force_error:9.2e} "
              f"{(len(near) + len(far)) / 1024:9.0f} {gen:6.2f} {speed:13.3e}")
    C.write_csv(args.out, "tables", rows)
    fig, ax, path = C.figure(args.out, "tables")
    for debye in sorted({r["debye_nm"] for r in rows}):
        rr = [r for r in rows if r["debye_nm"] == debye]
        ax.loglog([r["tolerance"] for r in rr], [r["KiB"] for r in rr], "o-", label=f"1/kappa = {debye} nm")
    ax.set(xlabel="table force tolerance", ylabel="KiB per table", title="table accuracy costs memory")
    ax.legend()
    C.save(fig, path)


if __name__ == "__main__":
    main()

"""Pair time of the Hertz-Mindlin contact in a coagulated cluster: gran/hertz/history (the deck's) vs granular.

Both apply the same forces (tests/effects/test_effect_contact.py runs both formulas against LAMMPS); the
question is what each costs where contacts dominate a step. The scene is paper_coagulated's physics in
the bulk state (no electrolysis, so no callback) with N particles placed as a close-packed 2D cluster
3 nm apart: with no barrier they fall into the primary minimum in the warm-up, and the timed run is a
bonded cluster (about 3 contacts per particle). Each variant runs the same steps, alternated, ``--repeats``
times; the figures are the best of each: LAMMPS's Pair time and the loop's CPU time per atom-step, and
their ratios granular / gran/hertz/history.

    .venv/bin/python benchmarks/bench_contact.py [--tiny] [--n 300] [--steps 30000] [--repeats 3]
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import _common as C
from bench_scaling import timing_breakdown

EFFECTS = ["van_der_waals", "double_layer", "contact", "drag", "brownian", "electrode"]
GRANULAR = ("granular hertz/material ${contact_E} ${contact_damping} ${contact_nu} "
            "tangential mindlin NULL ${contact_damping} ${contact_mu}")


def cluster_scene(n: int):
    """paper_coagulated with ``n`` particles in a hexagonal cluster on the cathode, 3 nm apart."""
    import numpy as np

    from epd.scene import load_scene, scene_from_dict

    d = load_scene("paper_coagulated").to_dict()
    a_um = d["particles"]["radius_nm"] * 1e-3
    pitch = 2 * a_um + 0.003
    cols = int(np.ceil(np.sqrt(n)))
    pos = [[(i % cols + 0.5 * ((i // cols) % 2)) * pitch + 2.0, a_um + 0.003 + (i // cols) * pitch * np.sqrt(3) / 2]
           for i in range(n)]
    d["particles"]["count"] = n
    d["particles"]["positions_um"] = pos
    d["domain"]["size_um"] = [max(40.0, (cols + 1) * pitch + 4.0), max(60.0, pos[-1][1] + 10.0)]
    d["numerics"]["min_gap_nm"] = 1.0
    d["effects"] = EFFECTS
    d["name"] = f"contact_cluster_n{n}"
    return scene_from_dict(d)


def variants(deck) -> dict:
    """The deck as built (gran/hertz/history) and the same deck with pair_style granular."""
    lines = []
    for line in deck.setup.splitlines():
        if line.startswith("pair_style") and "gran/hertz/history" in line:
            line = line.split(" gran/hertz/history")[0] + " granular" if "hybrid" in line else "pair_style granular"
        elif line.startswith("pair_coeff * * gran/hertz/history") or line == "pair_coeff * *":
            line = "pair_coeff * * " + GRANULAR
        lines.append(line)
    return {"gran/hertz/history": deck, "granular": dataclasses.replace(deck, setup="\n".join(lines) + "\n")}


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--steps", type=int, default=30000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    n, steps, reps = (40, 400, 1) if args.tiny else (args.n, args.steps, args.repeats)
    from epd.run import build_scene_deck, run_deck

    decks = variants(build_scene_deck(cluster_scene(n)))
    commands = [line for line in decks["granular"].setup.splitlines() if not line.startswith("#")]
    assert any("granular hertz/material" in c for c in commands) and not any("gran/hertz/history" in c for c in commands)
    best: dict[str, dict] = {}
    warm = max(2, steps // 5)
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(reps):
            for name, deck in decks.items():
                folder = Path(tmp) / f"{name.replace('/', '_')}_{rep}"
                c0 = time.process_time()
                run_deck(deck, folder / "warm", steps=warm, progress=False, comm=None, chunk_steps=warm)
                c1 = time.process_time()
                r = run_deck(deck, folder / "run", steps=warm + steps, progress=False, comm=None,
                             chunk_steps=warm + steps)
                cpu = (time.process_time() - c1) - (c1 - c0)  # the loop's CPU for `steps` steps (setup cancels)
                if cpu <= 0:  # runs so short that setup noise dominates (--tiny): the wall-clock figure instead
                    cpu = n * steps / r.atom_steps_per_s
                parts = timing_breakdown(folder / "run" / "log.lammps", n * (warm + steps))
                row = {"pair_style": name, "N": n, "steps": steps, "cpu_ns_per_atom_step": cpu / (n * steps) * 1e9,
                       **parts}
                print(f"   {name}, repeat {rep + 1}: {row['cpu_ns_per_atom_step']:.1f} ns/atom-step, "
                      f"pair {row.get('pair_wall_ns', float('nan')):.1f} ns", flush=True)
                if name not in best or row["cpu_ns_per_atom_step"] < best[name]["cpu_ns_per_atom_step"]:
                    best[name] = row
    ref = best["gran/hertz/history"]
    rows = list(best.values())
    for r in rows:
        r["step_ratio"] = r["cpu_ns_per_atom_step"] / ref["cpu_ns_per_atom_step"]
        r["pair_ratio"] = r.get("pair_wall_ns", 0.0) / ref["pair_wall_ns"] if ref.get("pair_wall_ns") else float("nan")
    C.finish(args.out, "contact", rows, ["pair_style", "N", "steps", "cpu_ns_per_atom_step", "step_ratio",
                                         "pair_wall_ns", "pair_ratio", "modify_wall_ns"],
             "Hertz-Mindlin contact in a bonded 2D cluster: cost per atom-step by pair style")
    fig, ax, path = C.figure(args.out, "contact")
    ax.bar([r["pair_style"] for r in rows], [r.get("pair_wall_ns", 0.0) for r in rows], label="pair")
    ax.bar([r["pair_style"] for r in rows], [r.get("modify_wall_ns", 0.0) for r in rows],
           bottom=[r.get("pair_wall_ns", 0.0) for r in rows], label="fixes")
    ax.set(ylabel="wall ns per atom-step", title=f"contact pair style, bonded cluster of {n}")
    ax.legend()
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    main()

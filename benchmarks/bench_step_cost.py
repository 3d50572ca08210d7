"""Where each step goes, per shipped scene: LAMMPS's timer split, each fix, the noise, the callback, the driver.

For each scene the deck runs side by side in one run, one variant at a time, on one rank:

- ``plain lmp``: the deck as written (``lmp -in in.lammps``; no Python, the callback fix is not armed),
  with LAMMPS's timer split of the loop (pair, neighbour lists, communication, modify = the fixes, output);
- ``- <fix>``: the same with one fix removed (``unfix`` before the run; the electrode's per-type tables
  count as one), so the difference to plain is what that fix costs;
- ``noise off``: ``fix brownian ... rng none`` (the Gaussian noise's cost);
- ``pairs + integrator``: every removable fix removed;
- ``epd run, callback off`` / ``epd run``: the run driver (``epd.run.run_deck``: chunks, checks, restarts,
  signals, progress) on the same deck without and with its callback (at the scene's interval, 100 in the
  shipped scenes). ``epd run, callback off`` over ``plain lmp`` is the driver's own overhead, ``epd run``
  over ``callback off`` the callback's.

The figure is CPU time per atom-step of the time loop, which on a machine shared with other work is
much less noisy than wall time: for plain lmp LAMMPS's loop time times its "% CPU use" (setup excluded),
for epd run the process CPU time of the driver's whole chunk loop (``Driver.run_steps``: every chunk's
setup, the checks between chunks, restarts, the final state), deck build and LAMMPS start excluded.
Variants are interleaved and repeated (best of R).

    .venv/bin/python benchmarks/bench_step_cost.py [--tiny] [--scenes paper_stable ...] [--atom-steps 1e7]
"""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import _common as C

KEEP = ("brownian", "nve/sphere", "enforce2d", "property/atom", "external")  # not removable: integrator, state
RUNNER = """
import sys, time
sys.path.insert(0, {here!r})
import _common  # noqa: F401 (puts epd on the path, as for this script)
from bench_step_cost import variant_deck
from epd.run import driver, run_deck
loop = driver.Driver.run_steps
cpu = []
def timed(self, stop):  # the CPU time of the driver's chunk loop
    t = time.process_time()
    try:
        return loop(self, stop)
    finally:
        cpu.append(time.process_time() - t)
driver.Driver.run_steps = timed
deck = variant_deck(sys.argv[1], sys.argv[2])
run_deck(deck, sys.argv[4], steps=int(sys.argv[3]), progress=False, comm=None)
print("cpu_s", sum(cpu))
"""


def removable_fixes(setup: str) -> dict[str, list[str]]:
    """Fix groups of a deck that can be removed one at a time: label -> fix IDs (per-type copies grouped)."""
    out: dict[str, list[str]] = {}
    for line in setup.splitlines():
        w = line.split("#", 1)[0].split()
        if len(w) > 3 and w[0] == "fix" and w[3] not in KEEP:
            label = re.sub(r"_t\d+$", "_t*", w[1])
            out.setdefault(f"{label} ({w[3]})", []).append(w[1])
    return out


def variant_deck(scene: str, variant: str):
    """The deck of ``scene`` for ``variant``: "epd" (as is), "epd_off" (no callback)."""
    from epd.deck import build_deck
    from epd.scene import load_scene

    deck = build_deck(load_scene(scene))
    if variant == "epd_off" and deck.callback is not None:
        setup = "\n".join(ln for ln in deck.setup.splitlines() if "fix epd_callback " not in ln) + "\n"
        deck = dataclasses.replace(deck, setup=setup, callback=None)
    return deck


def _run(cmd, cwd, env=None) -> str:
    res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    if res.returncode:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed: {(res.stdout + res.stderr)[-1500:]}")
    return res.stdout


def main(argv=None):
    from epd.deck import build_deck
    from epd.lammps_runtime import mpi_environment, venv_lib_dir
    from epd.run.lammps_log import log_timings
    from epd.scene import load_scene, shipped_scenes

    ap = C.parser(__doc__)
    ap.add_argument("--scenes", nargs="+", default=None, help="shipped scenes (default: all)")
    ap.add_argument("--atom-steps", type=float, default=1e7, help="atom-steps of the measured run per variant")
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args(argv)
    scenes = ["paper_stable"] if args.tiny else (args.scenes or shipped_scenes())
    lmp = str(venv_lib_dir().parent / "bin" / "lmp")
    env = mpi_environment()
    runner_env = {**os.environ, "OMP_NUM_THREADS": "1"}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        runner = tmp / "runner.py"
        runner.write_text(RUNNER.format(here=str(C.HERE)))
        for scene in scenes:
            deck = build_deck(load_scene(scene))
            n = int(deck._model.data["particles"]["count"]) if deck._model else 1
            steps = 500 if args.tiny else int(min(200_000, max(2000, args.atom_steps / n)))
            folder = tmp / f"deck_{scene}"
            deck.write(folder)
            base = deck.text().replace("run ${n_steps}", "")
            fixes = removable_fixes(deck.setup)
            plain = {"plain lmp": ""}
            plain.update({f"- {label}": "".join(f"unfix {f}\n" for f in ids) for label, ids in fixes.items()})
            if "rng gaussian" in base:
                plain["noise off"] = "#noise\n"
            plain["pairs + integrator"] = "".join(f"unfix {f}\n" for ids in fixes.values() for f in ids)
            cases = list(plain) + ["epd run, callback off"] + (["epd run"] if deck.callback is not None else [])
            best: dict[str, float] = {}
            timer: dict = {}  # repeat -> (CPU s, the plain run's LAMMPS timer split)
            for rep in range(args.repeats):
                for case in cases:
                    if case in plain:
                        text = base.replace("rng gaussian", "rng none") if case == "noise off" else base
                        (folder / "in.case").write_text(text + plain[case] + f"run {steps}\n")
                        _run(["nice", lmp, "-in", "in.case", "-log", "log.case", "-screen", "none"], folder, env)
                        run = log_timings(folder / "log.case")[-1]
                        cpu = run.loop_s * (run.cpu_pct or 100.0) / 100.0
                        if case == "plain lmp":
                            timer[rep] = (cpu, run.sections)
                    else:
                        out = tmp / f"{scene}_{rep}_{case.replace(' ', '_').replace(',', '')}"
                        v = "epd" if case == "epd run" else "epd_off"
                        text = _run(["nice", sys.executable, str(runner), scene, v, str(steps), str(out)], tmp,
                                    runner_env)
                        cpu = float(text.split("cpu_s")[-1])
                    best[case] = min(best.get(case, float("inf")), cpu / (n * steps) * 1e9)
            timer = min(timer.values(), key=lambda t: t[0])[1]  # the split of the fastest plain run
            ref = best["plain lmp"]
            loop = sum(v[1] for v in timer.values()) or 1.0
            for case in cases:
                row = {"scene": scene, "N": n, "steps": steps, "case": case, "ns_per_atom_step": best[case],
                       "ratio_to_plain": best[case] / ref}
                if case.startswith("- ") or case in ("noise off", "pairs + integrator"):
                    row["saved_ns"] = ref - best[case]
                if case == "plain lmp":
                    row.update({f"{k.lower()}_pct": 100 * v[1] / loop for k, v in timer.items()})
                if case == "epd run":
                    row["callback_ns"] = best[case] - best["epd run, callback off"]
                rows.append(row)
    cols = ["scene", "N", "case", "ns_per_atom_step", "ratio_to_plain", "saved_ns", "pair_pct", "neigh_pct",
            "modify_pct", "comm_pct", "other_pct"]
    C.finish(args.out, "step_cost", rows, cols, "where each step goes (CPU ns per atom-step, one rank)")
    fig, ax, path = C.figure(args.out, "step_cost")
    labels = [f"{r['scene']}: {r['case']}" for r in rows]
    ax.barh(labels, [r["ns_per_atom_step"] for r in rows])
    ax.invert_yaxis()
    ax.tick_params(axis="y", labelsize=6)
    ax.set(xlabel="CPU ns per atom-step", title="step cost per variant")
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    main()

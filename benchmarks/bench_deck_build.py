"""Deck build and LAMMPS read time, before and after merged state bins and the table cache, side by side.

For each scene, in fresh processes (best of R, cases interleaved): ``before`` = epd at git ref ``--before``
(default a3b010f: main before issue 10's deck work: equal state bins, no cache); ``after, no cache``
(EPD_CACHE_DIR=off); ``after, cold cache`` (an empty cache folder: builds and stores every table);
``after, warm cache`` (the same folder again: every table served from it). Each process times
``build_deck`` (model, tables, text), writing the files, and LAMMPS reading them (``commands_string`` of
the setup: read_data and the pair tables), and reports the state bins and the table bytes.

    .venv/bin/python benchmarks/bench_deck_build.py [--tiny] [--scenes paper_coagulated paper_stable]
                                                    [--before REF] [--repeats 3]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO
from pathlib import Path

import _common as C

CHILD = r"""
import json, os, sys, time
t0 = time.perf_counter()
import epd
from epd.deck import build_deck
from epd.lammps_runtime import new_lammps
from epd.scene import load_scene
t1 = time.perf_counter()
deck = build_deck(load_scene(sys.argv[1]))
t2 = time.perf_counter()
os.chdir(sys.argv[2]); deck.write(".")
t3 = time.perf_counter()
lmp = new_lammps(log="none")
lmp.commands_string(deck.setup)
t4 = time.perf_counter()
m = deck._model
cache = getattr(m, "table_cache", None)
print(json.dumps({"epd": epd.__file__, "import_s": t1 - t0, "build_deck_s": t2 - t1, "write_s": t3 - t2,
                  "lammps_read_s": t4 - t3, "bins": len(m.bins), "tables": len(m.tables),
                  "table_MB": sum(len(v.encode()) for k, v in deck.files.items() if k.endswith(".table")) / 1e6,
                  "cache_hits": cache.hits if cache else 0, "cache_misses": cache.misses if cache else 0}))
lmp.close()
"""


def _export(ref: str, into: Path) -> Path | None:
    """``workflow/`` of git ref ``ref`` extracted into ``into`` (None when the ref is not in this clone)."""
    try:
        data = subprocess.run(["git", "-C", str(C.REPO), "archive", ref, "workflow", "potentials"], capture_output=True,
                              check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    with tarfile.open(fileobj=BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    return into / "workflow"


def _measure(scene: str, workflow: Path, cache: str, folder: Path) -> dict:
    folder.mkdir(parents=True)
    env = {**os.environ, "PYTHONPATH": str(workflow), C_ENV: cache}
    out = subprocess.run([sys.executable, "-c", CHILD, scene, str(folder)], capture_output=True, text=True,
                         env=env, cwd=folder, timeout=1800)
    if out.returncode != 0:
        raise SystemExit(f"{scene} ({workflow}): {out.stderr[-2000:]}")
    res = json.loads(out.stdout.strip().splitlines()[-1])
    if not res.pop("epd").startswith(str(workflow)):
        raise SystemExit(f"{scene}: measured an epd outside {workflow}")
    return res


C_ENV = "EPD_CACHE_DIR"


def main() -> None:
    ap = C.parser(__doc__)
    ap.add_argument("--scenes", nargs="+", default=["paper_coagulated", "paper_stable"])
    ap.add_argument("--before", default="a3b010f", help="git ref of the 'before' epd (default: main before the "
                    "state-bin merge and the table cache)")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    scenes, repeats, before_ref = a.scenes, a.repeats, a.before
    if a.tiny:
        scenes, repeats, before_ref = ["two_particles"], 1, "HEAD"
    tmp = Path(tempfile.mkdtemp(prefix="bench_deck_"))
    before = _export(before_ref, tmp / "before")
    if before is None:
        print(f"   git ref {before_ref} not in this clone: no 'before' rows")
    after = C.REPO / "workflow"
    best: dict[tuple[str, str], dict] = {}
    n = 0
    for r in range(repeats):
        for scene in scenes:
            cache_dir = tmp / f"cache_{scene}_{r}"
            cases = [("after, no cache", after, "off"), ("after, cold cache", after, str(cache_dir)),
                     ("after, warm cache", after, str(cache_dir))]
            if before is not None:
                cases.insert(0, (f"before ({before_ref})", before, "off"))
            for case, wf, cache in cases:
                n += 1
                res = _measure(scene, wf, cache, tmp / f"run{n}")
                key = (scene, case)
                if key not in best or res["build_deck_s"] < best[key]["build_deck_s"]:
                    best[key] = {"scene": scene, "case": case, **res}
    rows = list(best.values())
    for row in rows:
        ref = best.get((row["scene"], f"before ({before_ref})"))
        if ref:
            row["build_ratio_to_before"] = row["build_deck_s"] / ref["build_deck_s"]
            row["read_ratio_to_before"] = row["lammps_read_s"] / ref["lammps_read_s"]
    cols = ["scene", "case", "bins", "tables", "table_MB", "build_deck_s", "lammps_read_s", "cache_hits",
            "cache_misses", "build_ratio_to_before", "read_ratio_to_before"]
    C.finish(a.out, "deck_build", rows, cols, f"deck build and LAMMPS read (best of {repeats}, fresh processes)")
    fig, ax, path = C.figure(a.out, "deck_build")
    labels = [f"{r['scene']}\n{r['case']}" for r in rows]
    x = range(len(rows))
    ax.bar(x, [r["build_deck_s"] for r in rows], label="build_deck (Python)")
    ax.bar(x, [r["lammps_read_s"] for r in rows], bottom=[r["build_deck_s"] for r in rows],
           label="LAMMPS reads the deck")
    ax.set_xticks(list(x), labels, rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("wall time (s)")
    ax.set_title("Deck build + LAMMPS read, before and after (fresh processes)", fontsize=9)
    ax.legend(fontsize=8)
    C.save(fig, path)


if __name__ == "__main__":
    main()

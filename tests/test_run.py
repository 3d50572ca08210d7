"""epd.run: a deck runs in chunks, writes its outputs, and chunking does not change the trajectory.

The driver tests use ``mini_deck`` below: a real :class:`epd.deck.Deck` (a subclass that keeps its own
resume commands) with a real LAMMPS setup (units micro, 2D, atom_style sphere + charge, pair_style table
from a small table written here, fix brownian, the callback fix, the dump), independent of the scene
and deck generators. The other driver tests (test_callback, test_resume, test_failures, test_mpi, ...)
import it from here.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from epd.deck import CallbackSpec, Deck

GAMMA = 7.9  # pg/us = 7.9e-9 kg/s, Stokes drag of a 420 nm sphere in water
RADIUS = 0.42  # um


# -- a hand-written Deck (the contract of docs/deck_run_interface.md) --------------------------


@dataclass(frozen=True)
class MiniScene:
    name: str = "mini"
    sha256: str = "0" * 64
    numerics: Mapping = field(default_factory=lambda: {"seed": 1234})

    def to_dict(self) -> dict:
        return {"name": self.name, "numerics": dict(self.numerics)}


@dataclass(frozen=True)
class MiniDeck(Deck):
    """A real Deck whose resume commands are written by hand (no scene model behind it)."""

    resume_part: str = ""

    def text(self) -> str:
        return f"{self.setup}\nvariable n_steps equal {self.n_steps}\nrun ${{n_steps}}\n"

    def resume_setup(self, restart_file: str) -> str:
        return f"read_restart {restart_file}\n{self.resume_part}"



def soft_table(name: str, strength: float, rc: float, rmin: float = 0.02, rmax: float = 2.0, n: int = 600) -> str:
    """Harmonic repulsion V = strength (rc - r)^2 for r < rc (LAMMPS energy units), as a table section."""
    r = np.linspace(rmin, rmax, n)
    e = np.where(r < rc, strength * (rc - r) ** 2, 0.0)
    f = np.where(r < rc, 2.0 * strength * (rc - r), 0.0)
    rows = "\n".join(f"{i + 1} {r[i]:.12g} {e[i]:.12g} {f[i]:.12g}" for i in range(n))
    return f"{name}\nN {n} R {rmin} {rmax}\n\n{rows}\n\n"


def grid_positions(n: int, lx: float, ly: float, spacing: float, y0: float, jitter: float, seed: int):
    """n points on a square grid of the given spacing starting at y0, jittered, inside [0, lx)."""
    rng = np.random.default_rng(seed)
    per_row = max(1, int(lx // spacing))
    pts = []
    for k in range(n):
        i, j = k % per_row, k // per_row
        pts.append((spacing * (i + 0.5), y0 + spacing * j, 0.0))
    pts = np.array(pts) + rng.uniform(-jitter, jitter, (n, 3)) * np.array([1, 1, 0])
    assert pts[:, 1].max() < ly, "box too small for the grid"
    return pts


def mini_deck(
    *,
    n: int = 40,
    lx: float = 12.0,
    ly: float = 30.0,
    spacing: float = 1.0,
    y0: float = 1.0,
    jitter: float = 0.15,
    positions=None,
    dt_us: float = 2.0,
    n_steps: int = 400,
    noise: bool = False,
    seed: int = 1234,
    strengths=(0.02, 0.05, 0.2),  # 1-1, 1-2, 2-2 (energy/um^2)
    rc: float = 1.2,
    push: float = 0.0,  # constant force towards the cathode (nN)
    wall_k: float | None = 0.5,
    callback_every: int | None = 10,
    handlers: Sequence[Callable] = (),
    dump_every: int = 50,
    restart_every: int = 200,
    thermo_every: int = 50,
    name: str = "mini",
    dt_limit_s: float | None = None,
    extra: str = "",
    processors: str = "",
) -> MiniDeck:
    """A small real 2D deck (the driver's test double of ``epd.deck.build_deck``)."""
    pos = grid_positions(n, lx, ly, spacing, y0, jitter, seed) if positions is None else np.asarray(positions)
    atoms = "\n".join(f"create_atoms 1 single {x:.10g} {y:.10g} 0.0" for x, y, _ in pos)
    tables = "".join(soft_table(t, s, rc) for t, s in zip(("T11", "T12", "T22"), strengths, strict=True))
    rng = "" if noise else " rng none"
    dynamics = f"""
pair_style table linear 600
pair_coeff 1 1 mini.table T11 {rc}
pair_coeff 1 2 mini.table T12 {rc}
pair_coeff 2 2 mini.table T22 {rc}
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
fix bd all brownian 298.0 {seed} gamma_t {GAMMA}{rng}
fix e2d all enforce2d
""".strip()
    if wall_k is not None:
        dynamics += f"\nfix cathode all wall/harmonic ylo EDGE {wall_k} 0.0 {RADIUS}"
    if push:
        dynamics += f"\nfix push all addforce 0.0 {-push} 0.0"
    if callback_every:
        dynamics += f"\nfix epd_callback all external pf/callback {callback_every} 1"
    dynamics += f"\ntimestep {dt_us}\nthermo {thermo_every}\nthermo_style custom step atoms pe\n"
    dump = f"dump epd_dump all custom {dump_every} dump.lammpstrj id type x y z radius q\n"
    dump_fmt = "dump_modify epd_dump format float %.10g sort id\n"
    setup = f"""# mini deck (tests/test_run.py)
units micro
atom_style hybrid sphere charge
dimension 2
boundary p f p
atom_modify map array
{f"processors {processors}" if processors else ""}
region box block 0 {lx} 0 {ly} -0.5 0.5
create_box 2 box
{atoms}
set group all diameter {2 * RADIUS} density 5.89
set group all charge 0.0
{dynamics}{extra}{dump}{dump_fmt}"""
    resume = f"{dynamics}{extra}{dump}dump_modify epd_dump append yes\n{dump_fmt}"
    spec = CallbackSpec("epd_callback", callback_every, tuple(handlers)) if callback_every else None
    return MiniDeck(
        scene=MiniScene(name=name, numerics={"seed": seed}),
        setup=setup,
        files={"mini.table": tables},
        n_steps=n_steps,
        dt_s=dt_us * 1e-6,
        dump_every=dump_every,
        restart_every=restart_every,
        thermo_every=thermo_every,
        callback=spec,
        seed=seed,
        resume_part=resume,
        dt_limit_s=math.inf if dt_limit_s is None else dt_limit_s,
    )


def dump_frames(path) -> list[tuple[int, np.ndarray]]:
    """(step, rows sorted by id) of every frame of a text dump (columns as written)."""
    frames = []
    lines = Path(path).read_text().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            nat = int(lines[i + 3])
            rows = np.array([[float(v) for v in ln.split()] for ln in lines[i + 9 : i + 9 + nat]])
            frames.append((step, rows[np.argsort(rows[:, 0])] if nat else rows))
            i += 9 + nat
        else:
            i += 1
    return frames


def y_band_handler(y_switch_m: float):
    """A handler that gives type 2 to particles below y_switch (a state that follows position)."""

    def handler(ctx):
        ctx.type[:] = np.where(ctx.x_m[:, 1] < y_switch_m, 2, 1)

    return handler


# -- tests --------------------------------------------------------------------------------------


@pytest.mark.lammps
def test_run_writes_outputs_and_run_json(tmp_path):
    from epd.run import run_deck

    deck = mini_deck(n=30, n_steps=400, push=0.01, handlers=[y_band_handler(3e-6)])
    res = run_deck(deck, tmp_path / "r", progress=False, comm=None)
    out = tmp_path / "r"
    for name in ("in.lammps", "mini.table", "log.lammps", "dump.lammpstrj", "run.json", "scene.yaml"):
        assert (out / name).exists(), name
    meta = json.loads((out / "run.json").read_text())
    rid = meta["run_id"]
    assert sorted(p.name for p in (out / "restart").iterdir()) == [f"restart.200.{rid}.bin", f"restart.400.{rid}.bin"]
    assert set(meta["restarts"]) == {f"restart.200.{rid}.bin", f"restart.400.{rid}.bin"}
    assert meta["restarts"][f"restart.400.{rid}.bin"]["bytes"] == (out / "restart" / f"restart.400.{rid}.bin").stat().st_size
    for key in ("lammps_units", "dimension", "dt_s", "seed", "steps", "simulated_time_s", "wall_time_s",
                "atom_steps_per_s", "scene_name", "scene_sha256", "scene", "epd_version", "lammps_version",
                "interaction"):
        assert key in meta, key
    assert meta["status"] == "completed"
    assert meta["lammps_units"] == "micro" and meta["dimension"] == 2
    assert meta["steps"] == 400 and meta["seed"] == 1234
    assert math.isclose(meta["simulated_time_s"], 400 * 2e-6, rel_tol=1e-12)
    assert meta["atom_steps_per_s"] > 1e4
    frames = dump_frames(out / "dump.lammpstrj")
    assert [s for s, _ in frames] == list(range(0, 401, 50)), "one frame per dump_every, none twice"
    # the handler's types are in the dump: type 2 exactly below y = 3 um (the state follows position)
    last = frames[-1][1]
    np.testing.assert_array_equal(last[:, 1], np.where(last[:, 3] < 3.0, 2, 1))
    assert res.callback["calls"] >= 40
    assert res.last_step == 400 and res.natoms == 30
    log = (out / "log.lammps").read_text()
    assert "Loop time" in log
    # LAMMPS' warnings are counted and summarised (the hybrid style's per-type masses, once per run command)
    n_warn = sum(1 for line in log.splitlines() if line.startswith("WARNING"))
    assert n_warn > 0 and meta["lammps_warnings"]["count"] == n_warn
    assert "per-atom masses will be used" in meta["lammps_warnings"]["messages"][0]["message"]
    assert meta["mpi_ranks"] == 1 and len(meta["run_id"]) == 12


@pytest.mark.lammps
def test_chunking_does_not_change_the_trajectory(tmp_path):
    """Chunk boundaries on callback steps (with type changes) give the same trajectory as one chunk."""
    from epd.run import run_deck

    deck = mini_deck(n=40, n_steps=300, push=0.02, handlers=[y_band_handler(2.5e-6)], restart_every=0)
    a = run_deck(deck, tmp_path / "a", progress=False, comm=None, chunk_steps=300)
    b = run_deck(deck, tmp_path / "b", progress=False, comm=None, chunk_steps=30)  # 10 boundaries on callback steps
    scale = np.abs(a.final["x"]).max()
    assert np.abs(a.final["x"] - b.final["x"]).max() / scale < 1e-12
    np.testing.assert_array_equal(a.final["type"], b.final["type"])
    # and the types did change during the run (the test exercises the rewind)
    assert (a.final["type"] == 2).any() and (a.final["type"] == 1).any()


def test_chunk_ends():
    from epd.run import chunk_ends

    assert list(chunk_ends(0, 1000, 300, 250)) == [250, 300, 500, 600, 750, 900, 1000]
    assert list(chunk_ends(300, 700, 300, 1000)) == [600, 700]
    assert list(chunk_ends(0, 5, 0, 0)) == [5]
    # lazy: the ends of a huge run are not built up front
    ends = chunk_ends(0, 10**19, 10**6, 10**5)
    assert [next(ends) for _ in range(3)] == [10**5, 2 * 10**5, 3 * 10**5]


def test_truncate_dump(tmp_path):
    from epd.run import truncate_dump

    p = tmp_path / "d"
    frame = "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS pp ff pp\n0 1\n0 1\n0 1\nITEM: ATOMS id\n"
    p.write_text("".join(frame.format(s) for s in (0, 100, 200, 300)))
    assert truncate_dump(p, 200) == 3
    assert p.read_text() == "".join(frame.format(s) for s in (0, 100, 200))

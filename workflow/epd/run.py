"""Run a deck in-process through the ``lammps`` Python module (driver side of docs/deck_run_interface.md).

API
---
``run_deck(deck, folder, steps=None, progress=True)``
    Write the deck into ``folder`` and run it from step 0. Returns a :class:`RunResult`.
``resume_deck(deck, folder, steps=None, progress=True)``
    Continue the run in ``folder`` from its last restart file, up to ``deck.n_steps`` (or
    ``steps`` more), appending to the dump and the log; step numbers and the clock continue.
``run_scene(scene, folder, ...)`` / ``resume_folder(folder, ...)``
    The same from a scene (path, shipped name or ``Scene``) or from a run folder (its
    ``scene.yaml``); what ``epd run`` calls.

How a run goes
--------------
The driver executes ``deck.setup``, installs the fix-external callback (:mod:`epd.callback`)
when the deck has one, and runs the steps in chunks (``run C``), so the progress bar, restart
files and checks are the driver's. Chunk ends fall on multiples of ``deck.restart_every`` and of
a chunk length of about 2e7 atom-steps (a couple of seconds; deterministic, so a run is
reproducible bit for bit; chunking does not change the trajectory, see epd.callback "Chunk
boundaries"). After every chunk the driver checks that no atom was lost and that all positions
and forces are finite (LAMMPS does not always stop on NaN), then writes
``restart/restart.<step>.bin`` when due and at the end. A failure (LAMMPS error, lost atoms,
non-finite values, an exception in a callback handler) becomes one :class:`epd.errors.SimulationError`
naming the scene, the step and the likely cause; the dumps and the restarts written before it are
kept, and ``run.json`` records ``status: "failed"`` and the message.

Files of a run folder: ``in.lammps`` and the deck's tables, ``scene.yaml`` (the validated scene,
used by ``--resume``), ``log.lammps``, ``dump.lammpstrj``, ``restart/``, ``run.json``
(docs/architecture.md "Run outputs").

MPI
---
``mpirun`` and the MPI library of the ``mpich`` wheel live in the venv; a native program only
finds ``libmpi`` through ``LD_LIBRARY_PATH`` set before it starts. Launch with::

    LD_LIBRARY_PATH=$PWD/.venv/lib .venv/bin/mpirun -np 2 .venv/bin/epd run SCENE -o DIR

or let epd do it: ``epd run SCENE -o DIR --np 2`` re-launches itself that way
(:func:`mpirun_command`). Under MPI every rank runs the same driver: mpi4py is imported before
LAMMPS is created with ``comm=MPI.COMM_WORLD``, handlers see each rank's local atoms, and only
rank 0 writes files other than LAMMPS' own and prints.
"""

from __future__ import annotations

import contextlib
import importlib.metadata
import json
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .contract import DECK_FILE, DUMP_FILE, DUMP_ID, LOG_FILE, RESTART_DIR, RUN_JSON, SCENE_FILE
from .callback import CallbackError, Dispatcher, property_atom_names
from .errors import InputError, SimulationError
from .lammps_runtime import mpi_environment, new_lammps, venv_lib_dir

CHUNK_ATOM_STEPS = 2e7  # target atom-steps per chunk (about 2 s at 1e7 atom-steps/s)

_RESTART_RE = re.compile(r"restart\.(\d+)\.bin$")
_INSTABILITY = (
    "lost atoms",
    "non-numeric",
    "out of range atoms",
    "too many neighbor",
    "neighbor list overflow",
    "invalid bin",
    "too many atoms",
    "not a number",
    "non-finite",
    "wall surface",
    "table inner cutoff",
)


@dataclass
class RunResult:
    """What a finished run (or run segment) did. ``final`` holds tag-sorted arrays of the end state."""

    folder: Path
    first_step: int
    last_step: int
    natoms: int
    wall_time_s: float
    atom_steps_per_s: float
    simulated_time_s: float
    restart: Path | None
    callback: dict | None = None
    final: dict = field(default_factory=dict)

    @property
    def steps_run(self) -> int:
        return self.last_step - self.first_step


# -- MPI ----------------------------------------------------------------------------------------

_MPI_SIZE_VARS = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS", "PMIX_SIZE", "SLURM_NTASKS")


def launched_under_mpi() -> bool:
    """True when this process was started by mpirun/mpiexec/srun with more than one rank."""
    for var in _MPI_SIZE_VARS[:4]:
        with contextlib.suppress(ValueError):
            if int(os.environ.get(var, "1")) > 1:
                return True
    return False


def world_comm():
    """``MPI.COMM_WORLD`` when launched under MPI with several ranks (mpi4py imported first), else None."""
    if not launched_under_mpi():
        return None
    from mpi4py import MPI  # noqa: PLC0415 - import before creating LAMMPS

    return MPI.COMM_WORLD if MPI.COMM_WORLD.Get_size() > 1 else None


def mpirun_command(np_: int, args: list[str]) -> tuple[list[str], dict[str, str]]:
    """The command and environment that run ``epd <args>`` on ``np_`` MPI ranks from this venv."""
    mpirun = venv_lib_dir().parent / "bin" / "mpirun"
    cmd = [str(mpirun), "-np", str(int(np_)), sys.executable, "-m", "epd.cli", *args]
    return cmd, mpi_environment()


# -- folders ------------------------------------------------------------------------------------


def restart_files(folder) -> list[tuple[int, Path]]:
    """The restart files of a run folder as (step, path), sorted by step."""
    d = Path(folder) / RESTART_DIR
    out = []
    if d.is_dir():
        for p in d.iterdir():
            m = _RESTART_RE.search(p.name)
            if m:
                out.append((int(m.group(1)), p))
    return sorted(out)


def last_restart(folder) -> tuple[int, Path] | None:
    files = restart_files(folder)
    return files[-1] if files else None


def truncate_dump(path, last_step: int) -> int:
    """Drop the frames of a text dump after ``last_step`` (a crashed run's tail). Returns frames kept."""
    path = Path(path)
    if not path.exists():
        return 0
    kept = 0
    cut = None
    with path.open("rb") as fh:
        offset = 0
        expect_step = False
        frame_start = 0
        for line in fh:
            if expect_step:
                step = int(line.split()[0])
                if step > last_step:
                    cut = frame_start
                    break
                kept += 1
                expect_step = False
            elif line.startswith(b"ITEM: TIMESTEP"):
                frame_start = offset
                expect_step = True
            offset += len(line)
    if cut is not None:
        with path.open("r+b") as fh:
            fh.truncate(cut)
    return kept


def chunk_ends(start: int, stop: int, restart_every: int, chunk: int) -> list[int]:
    """Steps at which chunks end: multiples of ``chunk`` and of ``restart_every`` in (start, stop], and stop."""
    ends = set()
    for every in (restart_every, chunk):
        if every and every > 0:
            s = (start // every + 1) * every
            ends.update(range(s, stop, every))
    ends.add(stop)
    return sorted(e for e in ends if start < e <= stop)


# -- the driver ---------------------------------------------------------------------------------


def _scene_name(deck) -> str:
    return str(getattr(deck.scene, "name", "scene"))


def _deep_get(obj, *path, default=None):
    for p in path:
        if obj is None:
            return default
        obj = obj.get(p) if isinstance(obj, dict) else getattr(obj, p, None)
    return default if obj is None else obj


class _Driver:
    def __init__(self, deck, folder, *, comm, progress, chunk_steps, ghost_sync, resume):
        self.deck = deck
        self.folder = Path(folder).resolve()
        self.comm = comm
        self.rank = comm.Get_rank() if comm is not None else 0
        self.nranks = comm.Get_size() if comm is not None else 1
        self.progress = progress and self.rank == 0
        self.chunk_steps = chunk_steps
        self.ghost_sync = ghost_sync
        self.resume = resume
        self.name = _scene_name(deck)
        self.dt_s = float(deck.dt_s)
        self.lmp = None
        self.dispatcher: Dispatcher | None = None
        self.last_restart: tuple[int, Path] | None = None
        self.step = 0
        self.first_step = 0
        self.natoms = 0
        self._initial = None
        self._good = None
        self._good_step = 0
        self.fail_step: int | None = None

    # collectives that degrade to no-ops in serial
    def barrier(self):
        if self.comm is not None:
            self.comm.Barrier()

    def allsum(self, v):
        return self.comm.allreduce(v) if self.comm is not None else v

    def allmin(self, v):
        if self.comm is None:
            return v
        from mpi4py import MPI  # noqa: PLC0415

        return self.comm.allreduce(v, op=MPI.MIN)

    def bcast(self, v):
        return self.comm.bcast(v, root=0) if self.comm is not None else v

    # -- messages ---------------------------------------------------------------------------

    def error(self, step: int, what: str, cause: str) -> SimulationError:
        self.fail_step = step
        kept = (
            f"restart/{self.last_restart[1].name}" if self.last_restart is not None else "no restart"
        )
        return SimulationError(
            f"scene {self.name!r}, step {step} (t = {step * self.dt_s:.6g} s): {what}; "
            f"likely cause: {cause} [kept: dumps and {kept} in {self.folder}]"
        )

    # -- state ------------------------------------------------------------------------------

    def local_state(self):
        lmp = self.lmp
        n = int(lmp.extract_global("nlocal"))
        tag = np.array(lmp.numpy.extract_atom("id", nelem=n), dtype=np.int64)
        x = np.array(lmp.numpy.extract_atom("x", nelem=n, dim=3), dtype=float).reshape(n, 3)
        r = np.array(lmp.numpy.extract_atom("radius", nelem=n), dtype=float)
        f = np.array(lmp.numpy.extract_atom("f", nelem=n, dim=3), dtype=float).reshape(n, 3)
        return tag, x, r, f

    def gathered_state(self, extra=("type", "q")) -> dict:
        """Tag-sorted global arrays of id, x, radius (+ type, q), on every rank."""
        tag, x, r, _ = self.local_state()
        n = len(tag)
        cols = {"id": tag, "x": x, "radius": r}
        for name in extra:
            if name == "q" and int(self.lmp.extract_setting("q_flag")) != 1:
                continue
            cols[name] = np.array(self.lmp.numpy.extract_atom(name, nelem=n))
        if self.comm is not None:
            cols = {k: np.concatenate(self.comm.allgather(v)) for k, v in cols.items()}
        order = np.argsort(cols["id"], kind="stable")
        return {k: v[order] for k, v in cols.items()}

    def check(self, step: int) -> None:
        """After a chunk: no lost atoms, finite positions and forces, no handler exception."""
        if self.dispatcher is not None:
            try:
                self.dispatcher.raise_if_failed()
            except CallbackError as exc:
                raise SimulationError(
                    f"scene {self.name!r}, step {exc.step}: {exc} [kept: dumps and restarts in {self.folder}]"
                ) from exc.original
        lmp = self.lmp
        n = int(lmp.extract_global("nlocal"))
        x = lmp.numpy.extract_atom("x", nelem=n, dim=3)
        f = lmp.numpy.extract_atom("f", nelem=n, dim=3)
        bad_x = int(n - np.isfinite(x).all(axis=1).sum()) if n else 0
        bad_f = int(n - np.isfinite(f).all(axis=1).sum()) if n else 0
        total, bad_x, bad_f = self.allsum(n), self.allsum(bad_x), self.allsum(bad_f)
        if total != self.natoms:
            what = f"lost atoms: {self.natoms - total} of {self.natoms} left the box"
            raise self.error(step, what, self.diagnose(step, "lost"))
        if bad_x or bad_f:
            what = f"non-finite values: {bad_x} positions and {bad_f} forces are NaN or inf"
            raise self.error(step, what, self.diagnose(step, "nonfinite"))

    def remember_good(self, step: int) -> None:
        self._good = self.local_state()
        self._good_step = step

    # -- diagnosis --------------------------------------------------------------------------

    def _gather(self, state):
        if state is None:
            return None
        if self.comm is None:
            return state
        return tuple(np.concatenate(self.comm.allgather(a)) for a in state)

    def diagnose(self, step: int, kind: str, message: str = "") -> str:
        """The likely cause of a failure, from the deck's limits, LAMMPS' message and the last good state.

        In this order: a time step over the deck's stability limit (``deck.dt_limit_s`` when the
        deck provides it); a particle at or behind the cathode wall (LAMMPS' wall error, or lost
        particles that were at or heading for y = 0); particles overlapping in the initial
        configuration (failure in the first chunk); otherwise a time step too large for the
        stiffest interaction.
        """
        dt = self.dt_s
        limit = getattr(self.deck, "dt_limit_s", None)
        limit = float(limit) if limit is not None else None
        try:
            good = self._gather(self._good)
            initial = self._gather(self._initial)
            now = self._gather(self.local_state())
        except Exception:  # noqa: BLE001 - diagnosis must not hide the failure
            good = initial = now = None
        if limit is not None and dt > limit:
            return (
                f"time step too large for the stiffest interaction: limit {limit:.3g} s, "
                f"dt = {dt:.3g} s; try {0.5 * limit:.3g} s"
            )
        cathode = (
            "particles rammed into the cathode (y = 0): the field is too strong for the contact "
            "softening; lower the current density or the time step, or stiffen the contact/wall"
        )
        low = message.lower()
        if "wall" in low and ("inside" in low or "surface" in low):
            return cathode
        if "table inner cutoff" in low:
            return ("two particles came closer than the pair table's inner cutoff: overlapping particles or "
                    f"a time step too large for the contact (dt = {dt:.3g} s); lower h_min or the time step")
        first_chunk = self._good_step == self.first_step
        if initial is not None and first_chunk:
            pair = _worst_overlap(initial[1], initial[2], self.box())
            if pair is not None and pair[2] > 0.5:
                i, j, frac = pair
                return (
                    f"particles overlap in the initial configuration (ids {int(initial[0][i])} and "
                    f"{int(initial[0][j])} overlap by {100 * frac:.0f} % of the smaller radius): "
                    "place them apart or soften the contact"
                )
        if good is not None:
            tag_g, x_g, r_g, f_g = good
            ylo = self.box()[0][1]
            lost = np.ones(len(tag_g), bool)
            if now is not None:
                tag_n, x_n, _, _ = now
                finite = np.isfinite(x_n).all(axis=1)
                ok = tag_n[finite & (x_n[:, 1] >= ylo)]
                lost = ~np.isin(tag_g, ok)
            if lost.any():
                near = x_g[lost, 1] < ylo + 2.5 * r_g[lost]
                fy, fx = f_g[lost, 1], np.abs(f_g[lost, 0])
                heading = (fy < 0) & (-fy > 2.0 * fx)
                if near.mean() > 0.5 or heading.mean() > 0.8:
                    return cathode
        base = "time step too large for the contact stiffness or the DLVO well"
        if limit is not None:
            return f"{base}: limit {limit:.3g} s, dt = {dt:.3g} s; try {0.5 * min(dt, limit):.3g} s"
        return f"{base} (dt = {dt:.3g} s): try {dt / 10:.3g} s"

    def box(self):
        boxlo, boxhi, _xy, _yz, _xz, periodicity, _ = self.lmp.extract_box()
        return np.array(boxlo), np.array(boxhi), np.array(periodicity, bool)

    # -- the run ----------------------------------------------------------------------------

    def prepare_folder(self) -> None:
        if self.rank == 0:
            self.folder.mkdir(parents=True, exist_ok=True)
            (self.folder / RESTART_DIR).mkdir(exist_ok=True)
            if not self.resume:
                self.deck.write(self.folder)
                _write_scene_yaml(self.deck.scene, self.folder / SCENE_FILE)
        self.barrier()

    def start_lammps(self, restart: tuple[int, Path] | None) -> None:
        if restart is None:
            self.lmp = new_lammps(log=LOG_FILE, comm=self.comm)
            setup = self.deck.setup
        else:
            self.lmp = new_lammps(log=None, comm=self.comm)
            self.lmp.command(f"log {LOG_FILE} append")
            setup = self.deck.resume_setup(f"{RESTART_DIR}/{restart[1].name}")
        self.lmp.command("variable epd_callback index 1")  # arms the deck's guarded fix external (callback set below)
        try:
            self.lmp.commands_string(setup)
        except Exception as exc:  # noqa: BLE001 - LAMMPS errors come as Exception
            what = "resuming" if restart is not None else "setting up"
            raise SimulationError(
                f"scene {self.name!r}: LAMMPS refused the deck while {what}: {_lammps_message(exc)}"
            ) from None
        if restart is not None and _has_dump(self.lmp, setup):
            # the frame at the restart step is already in the dump
            self.lmp.command(f"dump_modify {DUMP_ID} delay {restart[0] + 1}")
        spec = self.deck.callback
        if spec is not None:
            self.dispatcher = Dispatcher(
                self.lmp,
                spec.fix_id,
                spec.handlers,
                self.dt_s,
                comm=self.comm,
                prop_names=property_atom_names(setup),
                ghost_sync=self.ghost_sync,
            )
            self.dispatcher.install()
        self.natoms = int(self.lmp.get_natoms())
        self.step = self.first_step = int(self.lmp.extract_global("ntimestep"))
        self._initial = self.local_state()
        self.remember_good(self.step)

    def chunk_length(self) -> int:
        if self.chunk_steps:
            return int(self.chunk_steps)
        c = max(1, int(CHUNK_ATOM_STEPS / max(self.natoms, 1)))
        every = self.deck.callback.every if self.deck.callback is not None else 1
        return max(every, (c // every) * every)

    def write_restart(self, step: int) -> None:
        rel = f"{RESTART_DIR}/restart.{step}.bin"
        self.lmp.command(f"write_restart {rel}")
        self.last_restart = (step, self.folder / rel)

    def run_steps(self, stop: int) -> RunResult:
        lmp = self.lmp
        start = self.step
        # a zero-length first chunk computes the initial forces (checked, and kept for diagnosis)
        ends = [start, *chunk_ends(start, stop, int(self.deck.restart_every or 0), self.chunk_length())]
        bar = _progress_bar(self.progress, stop - start, self.name)
        t0 = time.perf_counter()
        try:
            for i, end in enumerate(ends):
                n = end - self.step
                post = "yes" if i == len(ends) - 1 else "no"
                try:
                    lmp.command(f"run {n} post {post}")
                except Exception as exc:  # noqa: BLE001 - LAMMPS errors come as Exception
                    step = int(lmp.extract_global("ntimestep"))
                    msg = _lammps_message(exc)
                    if type(exc).__name__ == "MPIAbortException":
                        print(f"epd run: error: scene {self.name!r}, step {step}: LAMMPS: {msg}", file=sys.stderr)
                        self.comm.Abort(1)
                    if any(k in msg.lower() for k in _INSTABILITY):
                        raise self.error(step, f"LAMMPS: {msg}", self.diagnose(step, "lammps", msg)) from None
                    raise self.error(step, f"LAMMPS: {msg}", "see log.lammps") from None
                self.step = end
                self.check(end)
                restart_due = end > start and (
                    end == stop or bool(self.deck.restart_every and end % self.deck.restart_every == 0))
                rewound = self.dispatcher.rewind(end) if self.dispatcher is not None else False
                if restart_due:
                    self.write_restart(end)
                if end == stop and rewound:
                    # leave the instance as the continuous run has it (post-handler state)
                    self.dispatcher.dispatch(end, int(lmp.extract_global("nlocal")))
                    self.check(end)
                self.remember_good(end)
                if bar is not None:
                    bar.update(n)
                    bar.set_postfix_str(f"t = {end * self.dt_s:.4g} s", refresh=True)
                if restart_due and self.rank == 0:
                    _update_json(self.folder / RUN_JSON, steps=end, simulated_time_s=end * self.dt_s,
                                 last_restart=f"{RESTART_DIR}/restart.{end}.bin")
        finally:
            if bar is not None:
                bar.close()
        wall = time.perf_counter() - t0
        final = self.gathered_state()
        steps_run = stop - start
        return RunResult(
            folder=self.folder,
            first_step=start,
            last_step=stop,
            natoms=self.natoms,
            wall_time_s=wall,
            atom_steps_per_s=self.natoms * steps_run / wall if wall > 0 else math.inf,
            simulated_time_s=stop * self.dt_s,
            restart=self.last_restart[1] if self.last_restart else None,
            callback=self.dispatcher.stats.as_dict() if self.dispatcher is not None else None,
            final=final,
        )

    def close(self):
        if self.lmp is not None:
            with contextlib.suppress(Exception):
                self.lmp.close()
            self.lmp = None


def _progress_bar(enabled: bool, total: int, name: str):
    if not enabled:
        return None
    from tqdm import tqdm  # noqa: PLC0415

    return tqdm(total=total, unit="step", unit_scale=True, file=sys.stderr, desc=name, dynamic_ncols=True,
                mininterval=0.5)


def _lammps_message(exc: BaseException) -> str:
    msg = " ".join(str(exc).split())
    return msg.removeprefix("ERROR: ").removeprefix("ERROR on proc 0: ")


def _has_dump(lmp, setup: str) -> bool:
    with contextlib.suppress(Exception):
        return bool(lmp.has_id("dump", DUMP_ID))
    return re.search(rf"^\s*dump\s+{DUMP_ID}\b", setup, re.M) is not None


def _worst_overlap(x, r, box):
    """(i, j, overlap / smaller radius) of the most overlapping pair, or None (periodic axes honoured)."""
    from scipy.spatial import cKDTree  # noqa: PLC0415

    if len(x) < 2:
        return None
    lo, hi, periodic = box
    span = hi - lo
    pts = np.array(x, float) - lo
    size = np.where(periodic, span, 4.0 * np.maximum(span, 1.0) + 4.0 * np.ptp(pts, axis=0))
    pts = np.where(periodic, np.mod(pts, span), pts - pts.min(axis=0) + 1.0)
    try:
        tree = cKDTree(pts, boxsize=size)
    except ValueError:
        tree = cKDTree(pts)
    pairs = tree.query_pairs(2.0 * float(np.max(r)), output_type="ndarray")
    if len(pairs) == 0:
        return None
    d = pts[pairs[:, 0]] - pts[pairs[:, 1]]
    d = np.where(periodic, d - span * np.round(d / np.where(span > 0, span, 1.0)), d)
    dist = np.linalg.norm(d, axis=1)
    ri, rj = r[pairs[:, 0]], r[pairs[:, 1]]
    frac = (ri + rj - dist) / np.minimum(ri, rj)
    k = int(np.argmax(frac))
    if frac[k] <= 0:
        return None
    return int(pairs[k, 0]), int(pairs[k, 1]), float(frac[k])


# -- run.json -----------------------------------------------------------------------------------


def _versions() -> dict:
    try:
        wheel = importlib.metadata.version("lammps")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover
        wheel = None
    return {"epd_version": __version__, "lammps_package_version": wheel}


def _interaction(deck) -> dict | None:
    inter = getattr(deck, "interaction", None)
    if callable(inter):
        inter = inter()
    if inter is None:
        return None
    return dict(inter) if not isinstance(inter, dict) else inter


def _scene_dict(scene):
    to_dict = getattr(scene, "to_dict", None)
    return to_dict() if callable(to_dict) else None


def _write_scene_yaml(scene, path: Path) -> None:
    d = _scene_dict(scene)
    if d is None:
        return
    import yaml  # noqa: PLC0415

    path.write_text(yaml.safe_dump(d, sort_keys=False))


def _base_json(driver: _Driver) -> dict:
    deck = driver.deck
    scene = deck.scene
    seed = getattr(deck, "seed", None)
    if seed is None:
        seed = _deep_get(scene, "numerics", "seed")
    return {
        "status": "running",
        "lammps_units": "micro",
        "dimension": int(driver.lmp.extract_setting("dimension")),
        "dt_s": driver.dt_s,
        "seed": seed,
        "steps": driver.step,
        "n_steps": int(deck.n_steps),
        "simulated_time_s": driver.step * driver.dt_s,
        "wall_time_s": 0.0,
        "atom_steps_per_s": None,
        "natoms": driver.natoms,
        "scene_name": driver.name,
        "scene_sha256": getattr(scene, "sha256", None),
        "scene": _scene_dict(scene),
        **_versions(),
        "lammps_version": str(driver.lmp.version()),
        "interaction": _interaction(deck),
        "dump_every": int(deck.dump_every),
        "restart_every": int(deck.restart_every),
        "thermo_every": int(deck.thermo_every),
        "callback_every": deck.callback.every if deck.callback is not None else None,
        "mpi_ranks": driver.nranks,
        "dt_limit_s": _finite_or_none(getattr(deck, "dt_limit_s", None)),
        "warnings": list(getattr(deck, "warnings", ()) or ()),
        "table_report": dict(getattr(deck, "table_report", {}) or {}),
        "segments": [],
        "last_restart": None,
        "error": None,
    }


def _finite_or_none(v):
    return float(v) if v is not None and math.isfinite(float(v)) else None


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=2, default=_json_default) + "\n")
    tmp.replace(path)


def _update_json(path: Path, **kw) -> None:
    data = _read_json(path)
    data.update(kw)
    _write_json(path, data)


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    return str(o)


def _finish_json(driver: _Driver, data: dict, seg: dict, result: RunResult | None, error: str | None) -> None:
    seg.update(
        end_step=driver.step if result is None else result.last_step,
        wall_time_s=result.wall_time_s if result is not None else seg.get("wall_time_s", 0.0),
        status="failed" if error else "completed",
    )
    if result is not None:
        seg["atom_steps_per_s"] = result.atom_steps_per_s
        seg["callback"] = result.callback
    data["segments"].append(seg)
    done = [s for s in data["segments"] if s.get("status") == "completed"]
    wall = sum(s["wall_time_s"] for s in done)
    atom_steps = sum(driver.natoms * (s["end_step"] - s["start_step"]) for s in done)
    step = result.last_step if result is not None else (driver.last_restart[0] if driver.last_restart else driver.step)
    data.update(
        status="failed" if error else "completed",
        steps=step,
        simulated_time_s=step * driver.dt_s,
        wall_time_s=wall,
        atom_steps_per_s=atom_steps / wall if wall > 0 else None,
        last_restart=f"{RESTART_DIR}/{driver.last_restart[1].name}" if driver.last_restart else None,
        error=error,
        failed_at_step=driver.fail_step if error else None,
    )
    _write_json(driver.folder / RUN_JSON, data)


# -- public API ---------------------------------------------------------------------------------


def _execute(deck, folder, *, steps, progress, comm, chunk_steps, ghost_sync, resume) -> RunResult:
    if comm == "auto":
        comm = world_comm()
    driver = _Driver(deck, folder, comm=comm, progress=progress, chunk_steps=chunk_steps,
                     ghost_sync=ghost_sync, resume=resume)
    restart = None
    if resume:
        if not (driver.folder / RUN_JSON).exists() and not driver.folder.is_dir():
            raise InputError("--resume", str(folder), "a run folder written by `epd run`")
        restart = last_restart(driver.folder)
        if restart is None:
            raise InputError("--resume", str(folder), f"a run folder with restart files in {RESTART_DIR}/")
        if steps is not None and int(steps) < 1:
            raise InputError("--steps", steps, "a positive number of steps")
        stop = int(deck.n_steps) if steps is None else restart[0] + int(steps)
        if stop <= restart[0]:
            raise InputError("--steps", steps, f"the run already reached step {restart[0]} of {deck.n_steps}; "
                             "pass --steps N to continue N more steps")
    else:
        stop = int(deck.n_steps) if steps is None else int(steps)
        if stop < 1:
            raise InputError("--steps", steps, "a positive number of steps")
    driver.prepare_folder()
    cwd = os.getcwd()
    os.chdir(driver.folder)
    result = None
    error = None
    data: dict = {}
    seg: dict = {}
    try:
        if resume and driver.rank == 0:
            truncate_dump(driver.folder / DUMP_FILE, restart[0])
        driver.barrier()
        driver.last_restart = restart
        driver.start_lammps(restart)
        limit = _finite_or_none(getattr(deck, "dt_limit_s", None))
        deck_warns = " ".join(getattr(deck, "warnings", ()) or ())
        if limit is not None and driver.dt_s > limit and driver.rank == 0 and "UNSTABLE TIME STEP" not in deck_warns:
            print(f"epd run: warning: scene {driver.name!r}: dt = {driver.dt_s:.3g} s is above the stability "
                  f"limit {limit:.3g} s of the stiffest interaction (forced through); watch for a failure",
                  file=sys.stderr)
        if driver.rank == 0:
            for w in getattr(deck, "warnings", ()) or ():
                print(f"epd run: warning: scene {driver.name!r}: {w}", file=sys.stderr)
            old = _read_json(driver.folder / RUN_JSON) if resume else {}
            data = _base_json(driver)
            if old:
                data["segments"] = list(old.get("segments", []))
            seg = {"start_step": driver.step, "end_step": None, "mpi_ranks": driver.nranks,
                   "resumed_from": f"{RESTART_DIR}/{restart[1].name}" if restart else None}
            _write_json(driver.folder / RUN_JSON, {**data, "segments": [*data["segments"], {**seg, "status": "running"}]})
        result = driver.run_steps(stop)
        return result
    except SimulationError as exc:
        error = str(exc)
        raise
    finally:
        try:
            if driver.rank == 0 and data:
                _finish_json(driver, data, seg, result, error)
        finally:
            driver.close()
            os.chdir(cwd)


def run_deck(deck, folder, *, steps: int | None = None, progress: bool = True, comm="auto",
             chunk_steps: int | None = None, ghost_sync: bool = True) -> RunResult:
    """Write ``deck`` into ``folder`` and run it from step 0 for ``steps`` (default ``deck.n_steps``) steps.

    ``comm``: an mpi4py communicator, None (serial) or "auto" (COMM_WORLD when launched under
    mpirun). ``chunk_steps`` overrides the chunk length (results do not depend on it).
    Raises :class:`epd.errors.SimulationError` on failure (one line, names scene, step and cause).
    """
    return _execute(deck, folder, steps=steps, progress=progress, comm=comm, chunk_steps=chunk_steps,
                    ghost_sync=ghost_sync, resume=False)


def resume_deck(deck, folder, *, steps: int | None = None, progress: bool = True, comm="auto",
                chunk_steps: int | None = None, ghost_sync: bool = True) -> RunResult:
    """Continue the run in ``folder`` from its last restart up to ``deck.n_steps`` (or ``steps`` more)."""
    return _execute(deck, folder, steps=steps, progress=progress, comm=comm, chunk_steps=chunk_steps,
                    ghost_sync=ghost_sync, resume=True)


def build_scene_deck(scene):
    """The deck of a scene given as a ``Scene``, a path or a shipped scene name."""
    from .deck import build_deck  # noqa: PLC0415 - deck side
    from .scene import load_scene  # noqa: PLC0415

    if not hasattr(scene, "sha256"):
        scene = load_scene(scene)
    return build_deck(scene)


def run_scene(scene, folder, **kw) -> RunResult:
    """``epd run SCENE -o DIR``: build the deck of ``scene`` and run it (keywords as :func:`run_deck`)."""
    return run_deck(build_scene_deck(scene), folder, **kw)


def resume_folder(folder, **kw) -> RunResult:
    """``epd run --resume DIR``: rebuild the deck from ``DIR/scene.yaml`` and continue the run."""
    folder = Path(folder)
    scene_file = folder / SCENE_FILE
    if not scene_file.exists():
        raise InputError("--resume", str(folder), f"a run folder written by `epd run` (with {SCENE_FILE})")
    deck = build_scene_deck(scene_file)
    deck_in = folder / DECK_FILE
    if deck_in.exists() and deck_in.read_text() != deck.text():
        raise InputError("--resume", str(folder), "a run whose deck the installed epd still generates "
                         "(in.lammps differs from the deck of scene.yaml; start a new run)")
    return resume_deck(deck, folder, **kw)

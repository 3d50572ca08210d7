"""Names shared by decks, runs and the analysis: the one place for file names, fix IDs and dump columns.

A run folder (docs/architecture.md "Run outputs") holds ``DECK_FILE`` and the deck's files, ``SCENE_FILE``,
``LOG_FILE``, ``DUMP_FILE``, ``RESTART_DIR/`` and ``RUN_JSON``. Decks name their dump ``DUMP_ID`` and the
fix-external callback ``CALLBACK_FIX``; the dump columns are ``DUMP_COLUMNS`` plus ``STATE_COLUMNS`` when
the particles carry a chemical state (electrolysis).
"""

from __future__ import annotations

DECK_FILE = "in.lammps"
DATA_FILE = "particles.data"
TABLE_FILE = "dlvo.table"
TABLE_FILE_FAR = "dlvo_far.table"
WALL_TABLE_FILE = "electrode.table"
WALL_TABLE_FILE_FAR = "electrode_far.table"
DUMP_FILE = "dump.lammpstrj"
LOG_FILE = "log.lammps"
RUN_JSON = "run.json"
SCENE_FILE = "scene.yaml"
RESTART_DIR = "restart"

DUMP_ID = "epd_dump"
CALLBACK_FIX = "epd_callback"
# the deck's fix external is guarded by this index variable (default 0: plain `lmp` runs with frozen states);
# whoever installs the callback defines it as 1 first with ARM_CALLBACK (an index variable is not redefined)
CALLBACK_SWITCH = "epd_callback"
ARM_CALLBACK = f"variable {CALLBACK_SWITCH} index 1"

DUMP_COLUMNS = ("id", "type", "x", "y", "z", "radius", "q")
STATE_COLUMNS = ("d_pH", "d_zeta_V", "d_kappa_per_m")  # per-atom state in SI (fix property/atom names)

# run folder bookkeeping (epd.run.folder): the lock held for a whole run, the space kept in reserve so
# run.json can still be written when the disk fills, and the restart names of a run
LOCK_FILE = ".epd.lock"
RESERVE_FILE = ".epd.reserve"
RUN_FILES = (DECK_FILE, SCENE_FILE, LOG_FILE, DUMP_FILE, RUN_JSON)  # written by every run besides the deck's files


def restart_name(step: int, run_id: str) -> str:
    """``restart.<step>.<run id>.bin``: the step comes first (decks read it from the name)."""
    return f"restart.{int(step)}.{run_id}.bin"

#: the overdamped integrator style (scene ``integrator.style``); the other is the inertial "dem"
OVERDAMPED = "brownian"

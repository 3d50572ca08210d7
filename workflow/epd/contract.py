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

DUMP_COLUMNS = ("id", "type", "x", "y", "z", "radius", "q")
STATE_COLUMNS = ("d_pH", "d_zeta_V", "d_kappa_per_m")  # per-atom state in SI (fix property/atom names)

#: the overdamped integrator style (scene ``integrator.style``); the other is the inertial "dem"
OVERDAMPED = "brownian"

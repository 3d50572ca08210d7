"""Shipped decks (lammps_inputs/, potentials/), kept in sync by tests/test_shipped_decks.py."""

from __future__ import annotations

from pathlib import Path

from .. import __version__
from ..contract import DATA_FILE
from .build import build_deck

# ---------------------------------------------------------------------------------------------
# shipped decks (lammps_inputs/, potentials/), kept in sync by tests/test_shipped_decks.py

SHIP_TABLE_BYTES = 1_000_000


def shipped_files(scene_name: str) -> dict[str, str]:
    """Repository files of a shipped scene: path (relative to the repo) -> text.

    ``lammps_inputs/<scene>/in.lammps`` and ``particles.data``; its tables as
    ``potentials/<scene>/<file>`` when they total at most 1 MB, otherwise a manifest
    ``potentials/<scene>.tables.json`` with the parameters and SHA-256 of each table file
    (``epd deck <scene> -o DIR`` regenerates them; the run driver writes them into the run folder).
    """
    import hashlib
    import json

    from ..scene import load_scene

    deck = build_deck(load_scene(scene_name))
    out = {f"lammps_inputs/{scene_name}/in.lammps": deck.text(),
           f"lammps_inputs/{scene_name}/{DATA_FILE}": deck.files[DATA_FILE]}
    tables = {k: v for k, v in deck.files.items() if k.endswith(".table")}
    if tables and sum(len(v) for v in tables.values()) <= SHIP_TABLE_BYTES:
        out.update({f"potentials/{scene_name}/{k}": v for k, v in tables.items()})
    elif tables:
        man = {"scene": scene_name, "scene_sha256": deck.scene.sha256, "epd_version": __version__,
               "regenerate": f"epd deck {scene_name} -o DIR", "table_report": dict(deck.table_report),
               "state_bins": [{"ph_lo": b.ph_lo, "ph_hi": b.ph_hi, "ph": b.ph, "zeta_V": b.zeta_V,
                               "kappa_per_m": b.kappa_per_m} for b in (deck._model.bins if deck._model else [])],
               "files": {k: {"bytes": len(v.encode()), "sha256": hashlib.sha256(v.encode()).hexdigest()}
                         for k, v in sorted(tables.items())}}
        out[f"potentials/{scene_name}.tables.json"] = json.dumps(man, indent=2, sort_keys=True) + "\n"
    return out


def write_shipped(repo_root, names=None) -> list[Path]:
    """Regenerate the shipped decks into the repository (``python -m epd.deck``)."""
    from ..scene import shipped_scenes

    written = []
    for name in names or shipped_scenes():
        for rel, text in shipped_files(name).items():
            p = Path(repo_root) / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
            written.append(p)
    return written

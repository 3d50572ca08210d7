"""Every run's coagulation time for the campaign table: simulated where the run coagulated, else predicted.

``t_c_source`` says which:

- ``simulated``: the analysis' t_c (the first time half the zone is primary-bound);
- ``predicted``: the run did not coagulate within its duration; t_c is the time the chemistry makes the
  zone's barrier vanish (epd.predicted_tc, horizon :data:`epd.predicted_tc.HORIZON_S`), from the scene the
  run recorded. Beyond the horizon ``t_c_s`` is empty and the class is the paper's slowest, ``t_c > 30 s``
  (the horizon is past 30 s).

``t_c_class`` is the paper's Fig. 4 class of that t_c (epd.campaign.table.tc_class). A prediction below the
run's duration, which the run did not confirm, is kept as predicted (docs/phase_diagrams.md counts them).

A prediction costs a second or two (the scene's model up to its time step); the table and the refinement,
which reads classes whenever the workflow loads, keep it in ``results/campaigns/<c>/predicted_tc/<point>.json``
under the SHA-256 of what decided it: the run's resolved scene without its seed, and the source of the
installed epd package (any code change recomputes). A file whose key differs is recomputed and replaced.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
import os
from pathlib import Path

from ..errors import InputError

SOURCES = ("simulated", "predicted")
STORE = "predicted_tc"


@functools.lru_cache(maxsize=1)
def _code_hash() -> str:
    """SHA-256 of the epd package's source and data files (what computes a prediction)."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".csv", ".json", ".yaml") and p.is_file()):
        h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def prediction_key(scene: dict) -> str:
    """What decides a run's prediction: its resolved scene without name, description and seed, and the code."""
    from ..scene import canonical_json

    body = {k: copy.deepcopy(v) for k, v in scene.items() if k not in ("name", "description")}
    if isinstance(body.get("numerics"), dict):
        body["numerics"].pop("seed", None)
    return hashlib.sha256((canonical_json(body) + _code_hash()).encode()).hexdigest()


def predicted_for_run(run: dict, cache: dict, key: str, store: Path | None = None) -> float:
    """The predicted t_c (s, inf beyond the horizon) of the scene recorded in ``run`` (run.json), cached in
    ``cache`` under ``key`` (the point id: the seed does not enter the chemistry) and, with ``store``, in the
    file ``store/<key>.json`` (module docstring)."""
    from ..predicted_tc import predict_tc
    from ..scene import scene_from_dict

    scene = run.get("scene")
    if not isinstance(scene, dict):
        raise InputError("run.json scene", None, "the resolved scene of the run (recorded by epd run)")
    if key in cache:
        return cache[key]
    want = prediction_key(scene) if store is not None else None
    path = store / f"{key}.json" if store is not None else None
    if path is not None and path.is_file():
        try:
            data = json.loads(path.read_text())
            if data.get("key") == want:
                cache[key] = math.inf if data["t_c_s"] is None else float(data["t_c_s"])
                return cache[key]
        except (OSError, ValueError, KeyError, TypeError):
            pass  # unreadable or half-written: recomputed below
    cache[key] = predict_tc(scene_from_dict(scene)).t_c_s
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        t = cache[key]
        tmp.write_text(json.dumps({"key": want, "t_c_s": t if math.isfinite(t) else None}) + "\n")
        tmp.replace(path)
    return cache[key]


def tc_columns(run: dict, t_c_simulated_s, cache: dict, key: str, store: Path | None = None) -> dict:
    """``t_c_s``, ``t_c_source`` and ``t_c_class`` of one run (see the module docstring)."""
    from .table import TC_CLASSES, tc_class

    if t_c_simulated_s is not None:
        return {"t_c_s": t_c_simulated_s, "t_c_source": "simulated", "t_c_class": tc_class(t_c_simulated_s)}
    t = predicted_for_run(run, cache, key, store)
    if math.isfinite(t):
        return {"t_c_s": t, "t_c_source": "predicted", "t_c_class": tc_class(t)}
    return {"t_c_s": None, "t_c_source": "predicted", "t_c_class": TC_CLASSES[-1][1]}

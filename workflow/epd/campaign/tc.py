"""Every run's coagulation time for the campaign table: simulated where the run coagulated, else predicted.

``t_c_source`` says which:

- ``simulated``: the analysis' t_c (the first time half the zone is primary-bound);
- ``predicted``: the run did not coagulate within its duration; t_c is the time the chemistry makes the
  zone's barrier vanish (epd.predicted_tc, horizon :data:`epd.predicted_tc.HORIZON_S`), from the scene the
  run recorded. Beyond the horizon ``t_c_s`` is empty and the class is the paper's slowest, ``t_c > 30 s``
  (the horizon is past 30 s).

``t_c_class`` is the paper's Fig. 4 class of that t_c (epd.campaign.table.tc_class). A prediction below the
run's duration, which the run did not confirm, is kept as predicted (docs/phase_diagrams.md counts them).
"""

from __future__ import annotations

import math

from ..errors import InputError

SOURCES = ("simulated", "predicted")


def predicted_for_run(run: dict, cache: dict, key: str) -> float:
    """The predicted t_c (s, inf beyond the horizon) of the scene recorded in ``run`` (run.json), cached in
    ``cache`` under ``key`` (the point id: the seed does not enter the chemistry)."""
    from ..predicted_tc import predict_tc
    from ..scene import scene_from_dict

    scene = run.get("scene")
    if not isinstance(scene, dict):
        raise InputError("run.json scene", None, "the resolved scene of the run (recorded by epd run)")
    if key not in cache:
        cache[key] = predict_tc(scene_from_dict(scene)).t_c_s
    return cache[key]


def tc_columns(run: dict, t_c_simulated_s, cache: dict, key: str) -> dict:
    """``t_c_s``, ``t_c_source`` and ``t_c_class`` of one run (see the module docstring)."""
    from .table import TC_CLASSES, tc_class

    if t_c_simulated_s is not None:
        return {"t_c_s": t_c_simulated_s, "t_c_source": "simulated", "t_c_class": tc_class(t_c_simulated_s)}
    t = predicted_for_run(run, cache, key)
    if math.isfinite(t):
        return {"t_c_s": t, "t_c_source": "predicted", "t_c_class": tc_class(t)}
    return {"t_c_s": None, "t_c_source": "predicted", "t_c_class": TC_CLASSES[-1][1]}

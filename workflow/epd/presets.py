"""Numerics presets a scene names with ``numerics.preset: fast | balanced | accurate``.

A preset is a set of defaults for numerics keys: a key the scene sets explicitly always wins, a key
it leaves out takes the preset's value instead of the schema default. Without ``numerics.preset``
nothing changes (the scene, its hash and its deck are exactly as before presets existed).

Presets set only resolution knobs (time-step safety, table tolerance, state bins, callback
interval), never the model approximations a scene states itself (``h_min_nm``,
``contact_softening``, cutoffs), whose effect on the outcomes the accuracy study reports separately.

PROVISIONAL: the values below are the study's reference (accurate), the settings of the shipped
paper scenes (balanced) and the coarsest settings the reduced study (benchmarks/accuracy_study.py
--reduced, README "Accuracy and cost") found within the seed-to-seed spread (fast). They will be
revised when the full study (``accuracy_study.py --full``) has run; see the README for the measured
errors and costs behind each value.
"""

from __future__ import annotations

PROVISIONAL = True

#: preset name -> {numerics key: value}
PRESETS: dict[str, dict[str, object]] = {
    "accurate": {"dt_safety": 0.5, "table_tolerance": 1e-4, "table_max_points": 200000, "state_bins": 16,
                 "callback_interval": 10},
    "balanced": {"dt_safety": 1.0, "table_tolerance": 1e-3, "state_bins": 8, "callback_interval": 100},
    "fast": {"dt_safety": 1.0, "table_tolerance": 1e-2, "state_bins": 2, "callback_interval": 1000},
}

NAMES = tuple(PRESETS)


def apply_preset(explicit: dict, numerics: dict, spec: dict) -> dict:
    """``numerics`` (validated, defaults filled) with the preset's values for keys not in ``explicit``.

    ``explicit`` is the scene's raw ``numerics`` mapping (what the user wrote), ``spec`` the schema's
    numerics fields (each preset value is validated like a user value, naming the preset). Without
    a ``preset`` key in ``explicit`` the result equals ``numerics`` without the ``preset`` entry.
    """
    out = dict(numerics)
    name = explicit.get("preset")
    if name is None:
        out.pop("preset", None)
        return out
    for key, value in PRESETS[name].items():
        if key not in explicit:
            out[key] = spec[key].check(f"numerics.preset {name}: numerics.{key}", value)
    return out

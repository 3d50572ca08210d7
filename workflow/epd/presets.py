"""Numerics presets a scene names with ``numerics.preset: fast | balanced | accurate``.

A preset is a set of defaults for numerics keys: a key the scene sets explicitly always wins, a key
it leaves out takes the preset's value instead of the schema default. Without ``numerics.preset``
nothing changes (the scene, its hash and its deck are exactly as before presets existed).

Presets set only resolution knobs (time-step safety, table tolerance, state bins, callback
interval), never the model approximations a scene states itself (``h_min_nm``,
``contact_softening``, cutoffs), whose effect on the outcomes the accuracy study reports separately.

PROVISIONAL: the values below are the study's reference (accurate), the settings of the shipped
paper scenes (balanced), and for fast the coarser table tolerance and state bins that the reduced
study (benchmarks/accuracy_study.py --reduced, 2 seeds; README "Accuracy and cost") found closest
to free. Two seeds cannot resolve errors below roughly the seed-to-seed spread, so the values will
be revised when the full study (``accuracy_study.py --full``, 4 seeds, 300 particles) has run; the
README gives each preset's measured error and cost.
"""

from __future__ import annotations

PROVISIONAL = True

#: preset name -> {numerics key: value}
PRESETS: dict[str, dict[str, object]] = {
    # the study's reference: half the stability limit, callback every 10 steps
    "accurate": {"dt_safety": 0.5, "table_tolerance": 1e-3, "table_max_points": 200000, "state_bins": 8,
                 "callback_interval": 10},
    # the shipped paper scenes' numerics
    "balanced": {"dt_safety": 1.0, "table_tolerance": 1e-3, "state_bins": 8, "callback_interval": 100},
    # coarser tables and fewer state bins (cheaper set-up); dt cannot exceed the stability limit
    "fast": {"dt_safety": 1.0, "table_tolerance": 1e-2, "state_bins": 4, "callback_interval": 100},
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

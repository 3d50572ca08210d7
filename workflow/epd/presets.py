"""Numerics presets a scene names with ``numerics.preset: fast | balanced | accurate``.

A preset is a set of defaults for numerics keys: a key the scene sets explicitly always wins, a key
it leaves out takes the preset's value instead of the schema default. Without ``numerics.preset``
nothing changes (the scene, its hash and its deck are exactly as before presets existed).

Presets set only resolution knobs (time-step safety, DLVO well resolution, table tolerance, state bins,
callback interval), never the model approximations a scene states itself (``h_min_nm``, ``contact_softening``,
cutoffs), whose effect on the outcomes the accuracy study reports separately.

Three presets, from finest to coarsest:

- ``accurate``: the accuracy study's reference (half the smallest time-step limit, tables to 1e-3, 8 state bins,
  the callback every 10 steps).
- ``balanced``: the DLVO well resolved at 0.2/kappa and 1.2x the smallest limit, the accurate tables and bins,
  the callback every 100 steps: the cheapest setting the study found indistinguishable from ``accurate``.
- ``fast``: coarser tables (1e-2), 4 state bins and 1.8x the smallest limit (the unbonded contact limit is
  capped lower, :data:`epd.effects.contact.SOFT_CONTACT_SAFETY_MAX`): cheaper set-up and steps, with errors the
  study states.

What each costs and how far it moves the outcomes is measured in the documentation's presets study
(docs/studies/presets.md), from the runs recorded in ``benchmarks/records/study_full``.
"""

from __future__ import annotations

#: preset name -> {numerics key: value}
PRESETS: dict[str, dict[str, object]] = {
    # the study's reference: half the smallest limit, callback every 10 steps
    "accurate": {"dt_safety": 0.5, "table_tolerance": 1e-3, "table_max_points": 200000, "state_bins": 8,
                 "callback_interval": 10},
    # the shipped paper scenes' tables, bins and callback interval; the DLVO well at 0.2/kappa and dt 1.2x the
    # limit (then usually the contact's): as close to accurate as the study resolves (docs/studies/presets.md)
    "balanced": {"dt_safety": 1.2, "well_resolution_debye": 0.2, "table_tolerance": 1e-3, "state_bins": 8,
                 "callback_interval": 100},
    # coarser tables and fewer state bins (cheaper set-up), dt 1.8x the limit
    "fast": {"dt_safety": 1.8, "table_tolerance": 1e-2, "state_bins": 4, "callback_interval": 100},
}

NAMES = tuple(PRESETS)


def dt_origin(numerics: dict) -> str:
    """Where a deck's dt comes from, for messages: "numerics.dt_safety 1.8 (preset fast)" or "numerics.dt_s 2e-07" ("" without numerics)."""
    if not numerics:
        return ""
    if numerics.get("dt_s", "auto") == "auto":
        out = f"numerics.dt_safety {numerics['dt_safety']:g}"
    else:
        out = f"numerics.dt_s {numerics['dt_s']:g}" + (", allow_unstable_dt" if numerics.get("allow_unstable_dt") else "")
    return out + (f" (preset {numerics['preset']})" if numerics.get("preset") else "")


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

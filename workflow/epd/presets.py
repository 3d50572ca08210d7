"""Numerics presets a scene names with ``numerics.preset: fast | balanced | accurate``.

A preset is a set of defaults for numerics keys: a key the scene sets explicitly always wins, a key
it leaves out takes the preset's value instead of the schema default. Without ``numerics.preset``
nothing changes (the scene, its hash and its deck are exactly as before presets existed).

Presets set only resolution knobs (time-step safety, table tolerance, state bins, callback
interval), never the model approximations a scene states itself (``h_min_nm``,
``contact_softening``, cutoffs), whose effect on the outcomes the accuracy study reports separately.

The time step (``dt_safety``, a multiple of the smallest limit; ``epd.deck.limits.DT_SAFETY_MAX`` = 1.8):
the limits are accuracy limits (gamma/k is where overdamped explicit Euler stops being oscillation-free; it is
linearly stable to 2 gamma/k). The reduced study (benchmarks/accuracy_study.py --reduced, 2 seeds; README
"Accuracy and cost") kept the state and every outcome of the three paper scenes within the spread of the other
knobs at 2x the limit, and lost paper_stable at 4x ("Pair distance < table inner cutoff"). So fast takes 1.8
(10 % under 2, a contact deviation still decays by 0.8 per step), balanced 1.4 (between the two settings the
study kept, 1x and 2x; a deviation decays by 0.4 per step), accurate 0.5 (the study's reference). A dt above
the limit is announced in the deck header and run.json (``Deck.warnings``), and a run that blows up says dt,
its limit and the preset in its error. Hard limits are not scaled above 1x: the contact where the primary
minimum is reachable, and gamma/(3 k_Hertz) where the bulk coagulates in it (effects/contact.py), so
paper_coagulated runs at 3.8e-8 s under every preset but accurate.

PROVISIONAL: the other values are the study's reference (accurate), the settings of the shipped paper scenes
(balanced), and for fast the coarser table tolerance and state bins that the reduced study found closest to
free. Two seeds cannot resolve errors below roughly the seed-to-seed spread, so the values will be revised
when the full study (``accuracy_study.py --full``, 4 seeds, 300 particles) has run; the README gives each
preset's measured error and cost.
"""

from __future__ import annotations

PROVISIONAL = True

#: preset name -> {numerics key: value}
PRESETS: dict[str, dict[str, object]] = {
    # the study's reference: half the smallest limit, callback every 10 steps
    "accurate": {"dt_safety": 0.5, "table_tolerance": 1e-3, "table_max_points": 200000, "state_bins": 8,
                 "callback_interval": 10},
    # the shipped paper scenes' tables, bins and callback interval; dt 1.4x the limit
    "balanced": {"dt_safety": 1.4, "table_tolerance": 1e-3, "state_bins": 8, "callback_interval": 100},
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

"""Numerics presets a scene names with ``numerics.preset: fast | balanced | accurate``.

A preset is a set of defaults for numerics keys: a key the scene sets explicitly always wins, a key
it leaves out takes the preset's value instead of the schema default. Without ``numerics.preset``
nothing changes (the scene, its hash and its deck are exactly as before presets existed).

Presets set only resolution knobs (time-step safety, DLVO well resolution, table tolerance, state bins,
callback interval), never the model approximations a scene states itself (``h_min_nm``, ``contact_softening``,
cutoffs), whose effect on the outcomes the accuracy study reports separately.

The values rest on the full accuracy study (``benchmarks/accuracy_study.py --full``: 300 particles at 10x the
paper's current, 0.5 s for the stable and flocculated states and 0.1 s for the coagulated one, 4 seeds (8 for
balanced and the candidates below), each setting paired with the reference of the same seed; README "Presets").
Each preset as a whole kept the state in every run. Stable and flocculated: packing moved by at most 0.3 (balanced,
8 seeds) and 1.4 (fast) seed spreads; psi6 is lowered by balanced (-0.064 and -0.180, 2.3 and 1.6 spreads, paired t
-1.6 and -2.7) and by fast on the flocculated scene (-0.16), at 0.29-0.30 and 0.22-0.33 of the reference's CPU. Coagulated:
f_primary within 1.3 spreads and t_c within 0.2, at 0.41 of the CPU for both (the hard contact limit binds, which
no preset scales). Single knobs:

- ``dt_safety`` (a multiple of the smallest limit; at most ``epd.deck.limits.DT_SAFETY_MAX`` = 1.8): 1x and 2x
  the well-resolution limit cost the flocculated deposit at most 1.6 spreads; 2x the contact limit lost one
  stable run of four ("Pair distance < table inner cutoff"), 1.8x none, and 1.8x the contact limit stopped all four
  flocculated runs (with the well at 0.2/kappa, where it binds), 1.38x (1.4 rounded down) 2 of 24 there and none
  of 32 stable ones: so the unbonded contact limit takes at most 1.4x (``effects.contact.SOFT_CONTACT_SAFETY_MAX``)
  and fast's 1.8 applies in full to the other limits. Hard
  limits (contacts that carry the DLVO attraction in the primary minimum) are never scaled above 1x: 1.4x the
  cluster contact limit stopped 4 of 4 coagulated runs (2x: 4 of 4), while every other knob there was free.
- ``well_resolution_debye`` 0.2 is not in any preset. Alone it is 1.9x cheaper on the flocculated scene with
  packing lower by 0.031 (2.0 spreads) in every seed; with fast's other values the contact limit binds instead,
  and 1.8x of it blew up all four flocculated runs.
- ``table_tolerance`` 1e-2 (fast) alone lowered the flocculated packing by 0.065 (4.2 spreads) in every seed at
  0.97x the CPU; fast as a whole did not show it (-0.022). Kept, with its error stated.
- The candidate "fast with table tolerance 1e-3 and the well at 0.2/kappa" (study row ``fast, tolerance 1e-3,
  well 0.2/kappa``) was closer to the reference (flocculated packing -0.011, psi6 +0.043) at 0.14x its CPU, but
  stopped 1 of 4 flocculated runs at 1.38x the contact limit, so it is not a preset: a preset must not stop.
- Both presets with the coarse well (study rows ``balanced, well 0.2/kappa`` and ``fast, well 0.2/kappa``, which
  the Fig. 3 triplet's 10-minute goal would need): both take 1.38x the contact limit on the flocculated scene;
  balanced's stopped 1 of 8 runs (packing -0.032, t -1.5, over the other 7). Over all rows 1.38x the contact
  limit with the coarse well stopped 2 of 24 flocculated runs (none of 32 stable ones), so the well stays at the
  schema's 0.1/kappa in every preset at 1.4.
- Balanced with the coarse well at ``dt_safety`` 1.2 (row ``balanced, well 0.2/kappa, dt_safety 1.2``, 8 seeds
  on each scene) ran 16 of 16 and came within 0.3 spreads of the reference on every outcome of both scenes
  (paired |t| <= 0.5; balanced: psi6 -0.064 and -0.180), at 0.20x the CPU on the flocculated scene (balanced
  0.29x) and 0.37x on the stable one (0.30x), its coagulated time step balanced's: the candidate for balanced.
  Not adopted yet: the report's Fig. 3 runs use balanced, so adopting it means running the report again (its
  runs are not kept with the repository: from nothing, about 3 hours of the 2-core machine).
- ``state_bins`` 2 and ``callback_interval`` 100 or 1000 were within 1.2 spreads (0.80-0.90x the CPU).
- Coagulated: every numerics knob was free (state 4/4, within 1 spread); only dt at 1x the hard limit saves
  much (0.45x), and no preset may go beyond it.
"""

from __future__ import annotations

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

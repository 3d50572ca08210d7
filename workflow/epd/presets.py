"""Numerics presets a scene names with ``numerics.preset: fast | balanced | accurate``.

A preset is a set of defaults for numerics keys: a key the scene sets explicitly always wins, a key
it leaves out takes the preset's value instead of the schema default. Without ``numerics.preset``
nothing changes (the scene, its hash and its deck are exactly as before presets existed).

Presets set only resolution knobs (time-step safety, DLVO well resolution, table tolerance, state bins,
callback interval), never the model approximations a scene states itself (``h_min_nm``, ``contact_softening``,
cutoffs), whose effect on the outcomes the accuracy study reports separately.

The values rest on the full accuracy study (``benchmarks/accuracy_study.py --full``: 300 particles at 10x the
paper's current, 0.5 s for the stable and flocculated states and 0.1 s for the coagulated one, 4 seeds (8 for
balanced), each setting paired with the reference of the same seed; README "Presets"; the runs of its rows since
fe3e76b are in benchmarks/records/study_full):

- ``balanced`` (since the 8-seed rows of the full study; before: ``dt_safety`` 1.4 with the schema's well at 0.1/kappa, study row
  ``balanced before (dt_safety 1.4, well 0.1/kappa)``): the DLVO well resolved at 0.2/kappa and ``dt_safety`` 1.2.
  Over 8 seeds on each scene (16 of 16 ran) within 0.3 seed spreads of the reference on every outcome (paired
  |t| <= 0.5), at 0.20x the reference's CPU on the flocculated scene and 0.37x on the stable one; the balanced
  before took 0.29x and 0.30x and lowered psi6 by 0.180 (t -2.7) and 0.064. With the coarse well the contact
  limit binds: at 1.38x it (``dt_safety`` 1.4) 1 of 8 flocculated runs stopped and 7 lost packing (-0.032), at
  1.2x none of 36 runs of three rows stopped. On the coagulated scene its time step is the hard cluster limit,
  as before (3.8e-8 s): f_primary within 1.3 spreads, t_c within 0.2 (4 seeds, the same deck).
- ``fast``: coarser tables (1e-2) and fewer state bins (4), ``dt_safety`` 1.8: state kept in every run,
  packing within 1.4 spreads, psi6 -0.16 (flocculated), at 0.22x (flocculated) and 0.20-0.33x (stable) the CPU.
  It keeps the well at 0.1/kappa: with the coarse well its contact limit binds at 1.38x, which stopped 2 of 24
  flocculated runs over all rows. So on a flocculated scene, where the well binds, balanced is now as cheap as
  fast and closer to accurate; fast saves where the contact binds and in set-up (fewer tables).
- ``dt_safety`` (a multiple of the smallest limit; at most ``epd.deck.limits.DT_SAFETY_MAX`` = 1.8): 1x and 2x
  the well-resolution limit cost the flocculated deposit at most 1.6 spreads; 2x the contact limit lost one
  stable run of four ("Pair distance < table inner cutoff"), 1.8x none, and 1.8x the contact limit stopped all four
  flocculated runs (with the well at 0.2/kappa, where it binds), 1.38x (1.4 rounded down) 2 of 24 there and none
  of 32 stable ones: so the unbonded contact limit takes at most 1.4x (``effects.contact.SOFT_CONTACT_SAFETY_MAX``)
  and fast's 1.8 applies in full to the other limits. Hard
  limits (contacts that carry the DLVO attraction in the primary minimum) are never scaled above 1x: 1.4x the
  cluster contact limit stopped 4 of 4 coagulated runs (2x: 4 of 4), while every other knob there was free.
- ``well_resolution_debye`` 0.2 alone (dt_safety 1 or 1.2) lowers the flocculated packing by 0.031 over 4 and 8
  seeds (t -3.3, -1.6): a bias balanced's other values do not show (its packing +0.002 over 8 seeds).
- ``table_tolerance`` 1e-2 (fast) alone lowered the flocculated packing by 0.065 (4.2 spreads) in every seed at
  0.97x the CPU; fast as a whole did not show it (-0.022). Kept, with its error stated.
- The candidate "fast with table tolerance 1e-3 and the well at 0.2/kappa" (study row ``fast, tolerance 1e-3,
  well 0.2/kappa``) was closer to the reference (flocculated packing -0.011, psi6 +0.043) at 0.14x its CPU, but
  stopped 1 of 4 flocculated runs at 1.38x the contact limit, so it is not a preset: a preset must not stop; at
  ``dt_safety`` 1.2 it ran 4 of 4 with psi6 -0.196 (t -3.9), no better than fast.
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
    # the shipped paper scenes' tables, bins and callback interval; the DLVO well at 0.2/kappa and dt 1.2x the
    # limit (then usually the contact's): within 0.3 seed spreads of accurate on every outcome over 8 seeds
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

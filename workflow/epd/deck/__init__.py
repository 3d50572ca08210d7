"""LAMMPS decks from scenes (deck side of docs/deck_run_interface.md).

``build_deck(scene) -> Deck`` turns a validated :class:`epd.scene.Scene` into a readable LAMMPS input
(``units micro``) plus its files (particles.data, DLVO tables) and, when the scene has
``electrolysis``, a :class:`CallbackSpec` whose handlers the run driver calls every N steps.

Deck layout (fixed order): header (what it does, effects, time step and its limits, contact softening,
tables and their measured errors), variables (every number is a named ``variable``), settings,
particles, force model (one section per effect, registry order), fixes (integrator, domain walls,
enforce2d), output, run.

Per-particle state: state bins
------------------------------
A particle's DLVO interaction depends on its local pH (zeta) and ionic strength (kappa). The pH range
the run can reach (``epd.physics.electrochem.ph_range`` over the box height and the duration, plus
the bulk pH0) is split into K = ``numerics.state_bins`` equal pH bins; each bin carries
(pH centre, zeta(pH centre), kappa at that pH along the model's own history). One LAMMPS atom type
per (bin, size class), one ``pair_style table`` section per type pair built from both particles'
(zeta, kappa) (kappa of a mixed pair: the mean), and the callback reassigns types. Why this design:
the pair force then costs what a plain tabulated pair costs (no per-pair Python, no per-step
re-tabulation), the per-pair interaction uses *both* particles' states, and K is an explicit accuracy
knob (the zeta/kappa error is at most half a bin width in pH). The drift charge is not binned: the
callback sets each particle's q from its exact local mobility and field. Without electrolysis K = 1
(the bulk state). Neighbouring bins then merge while every felt pair (and wall) potential stays within
``numerics.state_merge_tolerance_kT`` of the unmerged one (``state_bins``); a flat pH range gives one bin.
Tables are looked up by content in the user's table cache first (``epd.tables.TableCache``).

Time step
---------
At build time dt is checked against the limits of the stiffest interaction (reported in the header):
overdamped contact gamma/k_Hertz and DLVO restoring stiffness gamma/k (only a *restoring* slope,
-dF/dh > 0, limits the stability of explicit steps; the attractive vdW slope only accelerates a fall
into contact, where the Hertz limit applies); inertial: half the edge of velocity Verlet with the drag in
post_force, 2m/(gamma + sqrt(gamma^2 + 4 lambda k m)) (physics.contact.inertial_dt_limit); with thermal noise
and DLVO, the well resolution sqrt(2 D dt) <= 1/(10 kappa_max), where a felt landscape has a barrier or a
secondary well beyond 0.5 kT (effects/brownian.py ``debye_structure``). The Hertz stiffness is taken at the
overlap where the Hertz force balances the largest compressive load: the drift/gravity push plus,
when the primary minimum is reachable (no barrier above 15 kT that the push cannot overcome), the
deepest DLVO attraction. ``dt_s: auto`` takes ``dt_safety`` x the smallest limit (up to ``limits.DT_SAFETY_MAX``
= 1.8, below explicit Euler's 2 gamma/k; a limit in ``model.dt_limit_caps`` takes at most its cap: the contact
loaded by a reachable primary minimum 1x, the unbonded contact 1.4x; every limit of an inertial integrator 1x);
above 1x Deck.warnings, the header and run.json say so. A ``dt_s`` beyond the same bound is refused with the limit and a suggested step, unless ``numerics.allow_unstable_dt`` (then they warn). The Hertz overlap under that load must stay within numerics.table_inner_overlap / 3 of the
contact distance (the tables' reach; for the electrode tables 2 x that of the radius): a contact softened below
the DLVO attraction is refused at build (naming the softening that works) instead of stopping LAMMPS mid-run
with "Pair distance < table inner cutoff" the first time two particles coagulate.

Cutoffs (epd.pair_potential): every pair table ends at one gap h_cut, the smallest beyond which the work of the
omitted forces stays below numerics.cutoff_tolerance_kT (default 0.05 kT) for every pair of states; the wall tables
likewise from the sphere-plate terms. When numerics.max_cutoff_nm prevents it (pure water: 1/kappa ~ 1 um) the
deck warns (header, Deck.warnings, run.json) with the energy lost and the cap that would remove it; the cap itself
is kept (raising it is a cost decision). The header and ``table_report["felt_landscapes"]`` give, per pair of
state bins, the landscape the particles feel (the tabulated force integrated inward from the cutoff).

Modules: ``model`` (size classes, the model of a scene), ``state_bins`` (bins and their merge), ``pair_tables``
and ``wall_tables`` (cutoffs, tables, the felt report), ``limits`` (time step), ``placement`` (initial positions, data file),
``render`` (DeckContext, header, deck text), ``build`` (Deck, build_deck), ``shipped`` (the repository's decks).

"""

from __future__ import annotations

from .build import CallbackSpec, Deck, build_deck
from .model import Model, SizeClass, StateBin, build_model, time_step_and_regime, time_step_plan
from .pair_tables import felt_landscapes, table_range_um
from .render import DeckContext
from .shipped import shipped_files, write_shipped
from .wall_tables import wall_range_um

__all__ = ["CallbackSpec", "Deck", "DeckContext", "Model", "SizeClass", "StateBin", "build_deck", "build_model",
           "felt_landscapes", "shipped_files", "table_range_um", "time_step_and_regime", "time_step_plan", "wall_range_um", "write_shipped"]

"""State of the suspension ahead of the deposit (stable / flocculated / coagulated) and the
coagulation transition time t_c (paper sections 3.2 and 4).

The zone: the particles that are not in the deposit (:func:`~epd.analysis.deposit.find_deposit`)
and, when ``zone_thickness_m`` is given, lie within that distance above the mean deposit front
(default: every particle not in the deposit). With the bonds of
:class:`~epd.analysis.bonds.BondClassifier` (to any particle):

- f_primary: fraction of zone particles with at least one primary-minimum bond;
- f_secondary: fraction with a secondary-minimum bond and no primary one;
- f_bound = f_primary + f_secondary.

Criteria (:class:`StateCriteria`, thresholds stated here and in the docs):

- **coagulated**  if f_primary >= 0.5 (most of the suspension ahead is in primary contact:
  the paper's DLA-like clusters of strongly attracting particles);
- **flocculated** if not coagulated and f_secondary >= 0.3 (regions of particles weakly bound
  in the secondary minimum);
- **stable**      otherwise (particles mutually repel; a suspension on its way to coagulation,
  0 < f_primary < 0.5, stays "stable" until t_c);
- **undetermined** when the zone holds fewer than ``min_particles`` (5) particles;
- **unknown** when the DLVO interaction is unknown (a dump without run.json, scene or
  parameters: ``Interaction.known`` False); fractions are then NaN and t_c is None.

Without a cathode (no deposit) the zone is every particle.

The deposit's state (``deposit_state``): the same criteria applied to the particles of the
deposit (:func:`~epd.analysis.deposit.find_deposit`), with the same bonds (the felt potential of
each particle's state bin, to any particle). Once every particle has deposited the zone is empty
and its state ``undetermined``; the deposit then still shows what the paper's Fig. 3 shows: pairs
that repelled each other keep gaps outside every well (stable), flocs keep their secondary-minimum
gaps (flocculated), coagulated clusters keep their primary contacts (coagulated). The deposit is
not the zone: its pairs are pressed together by the field, so a deposit state is reported as such
and never replaces a determined zone state. ``state_resolved`` is the zone's state where it is
determined, else the deposit's; ``state_source`` says which ("zone", "deposit" or None when
neither is determined).

The coagulation transition time t_c is the time at which f_primary in the zone first reaches
the same threshold (0.5), linearly interpolated between the last frame below it and the first
frame at or above it (the first frame's time if it is already there); None if never reached.
The DLVO regime of the zone's median parameters (``Landscape.regime``) is reported alongside
as ``regime_dlvo`` as a cross-check; it does not enter the classification.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .base import FrameAnalysis
from .bonds import PRIMARY, SECONDARY, BondClassifier
from .deposit import DepositSettings, find_deposit
from .dump import Frame

STATES = ("stable", "flocculated", "coagulated", "undetermined", "unknown")


@dataclass(frozen=True)
class StateCriteria:
    """Thresholds of the state classification (fractions of zone particles)."""

    coagulated_fraction: float = 0.5
    flocculated_fraction: float = 0.3
    min_particles: int = 5

    def __post_init__(self):
        for name in ("coagulated_fraction", "flocculated_fraction"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0.0 < v <= 1.0):
                raise InputError(name, v, "a fraction in (0, 1]")
        if not (isinstance(self.min_particles, (int, np.integer)) and self.min_particles >= 1):
            raise InputError("min_particles", self.min_particles, "an integer >= 1")

    def classify(self, f_primary: float, f_secondary: float, n_zone: int) -> str:
        if n_zone < self.min_particles or not np.isfinite(f_primary):
            return "undetermined"
        if f_primary >= self.coagulated_fraction:
            return "coagulated"
        if f_secondary >= self.flocculated_fraction:
            return "flocculated"
        return "stable"


def zone_mask(frame: Frame, settings: DepositSettings = DepositSettings(), zone_thickness_m: float | None = None):
    """Particles of the suspension ahead of the deposit (see the module docstring)."""
    dep = find_deposit(frame, settings)
    mask = ~dep.mask
    if zone_thickness_m is not None and frame.has_cathode:
        y = frame.positions_m[:, 1] - frame.cathode_y_m
        mask &= y <= dep.front_mean_m + zone_thickness_m
    return mask


def dlvo_known(frame: Frame, classifier: BondClassifier) -> bool:
    """Whether the bonds of ``frame`` can be judged: the interaction was given (not defaults)."""
    return bool((classifier.interaction or frame.interaction).known)


def bound_fractions(frame: Frame, classifier: BondClassifier, mask: np.ndarray):
    """(f_primary, f_secondary, n) over ``mask`` (NaN fractions for an empty mask or an unknown interaction)."""
    n = int(mask.sum())
    if n == 0 or not dlvo_known(frame, classifier):
        return float("nan"), float("nan"), n
    pk = classifier.classify(frame).particle_kind()[mask]
    return float(np.mean(pk == PRIMARY)), float(np.mean(pk == SECONDARY)), n


def coagulation_time(times, fractions, threshold: float):
    """(t_c, k): first crossing of ``threshold`` by ``fractions`` over ``times``, linearly
    interpolated from the previous frame; (None, None) if never reached. NaN fractions never count."""
    t = np.asarray(times, dtype=float)
    f = np.asarray(fractions, dtype=float)
    hit = np.nonzero(np.isfinite(f) & (f >= threshold))[0]
    if hit.size == 0:
        return None, None
    k = int(hit[0])
    if k == 0 or not np.isfinite(f[k - 1]) or not np.isfinite(t[k - 1]) or f[k] == f[k - 1]:
        return (float(t[k]) if np.isfinite(t[k]) else None), k
    tc = t[k - 1] + (threshold - f[k - 1]) * (t[k] - t[k - 1]) / (f[k] - f[k - 1])
    return (float(tc) if np.isfinite(tc) else None), k


def resolve_state(zone_state: str, deposit_state: str):
    """(state, source): the zone's state where determined, else the deposit's (see the module docstring)."""
    if zone_state != "undetermined":
        return zone_state, "zone"
    if deposit_state not in ("undetermined", "unknown"):
        return deposit_state, "deposit"
    return "undetermined", None


class SuspensionState(FrameAnalysis):
    """The state of the suspension ahead of the deposit per frame, and t_c.

    Parameters: ``classifier`` (:class:`BondClassifier`), ``criteria`` (:class:`StateCriteria`),
    ``settings`` (:class:`DepositSettings`), ``zone_thickness_m`` (None = all non-deposit particles).

    Results per frame: ``state`` (list of str, one of STATES), ``f_primary``, ``f_secondary``,
    ``f_bound``, ``n_zone``, ``regime_dlvo`` (list of str or None); the deposit's ``deposit_state``,
    ``deposit_f_primary``, ``deposit_f_secondary``, ``n_deposit`` (the same criteria over the
    deposit's particles) and ``state_resolved``/``state_source`` (:func:`resolve_state`).
    Scalars: ``t_c_s`` (s or None), ``t_c_step`` (interpolated step or None), ``t_c_frame`` (the
    first frame at/above the threshold), ``threshold`` (= criteria.coagulated_fraction).
    """

    def __init__(self, trajectory, classifier: BondClassifier | None = None, criteria: StateCriteria | None = None,
                 settings: DepositSettings | None = None, zone_thickness_m: float | None = None,
                 verbose: bool = False, **reader):
        super().__init__(trajectory, verbose=verbose, **reader)
        if zone_thickness_m is not None and not (np.isfinite(zone_thickness_m) and zone_thickness_m > 0):
            raise InputError("zone_thickness_m", zone_thickness_m, "None or a length > 0 m")
        self.classifier = classifier or BondClassifier()
        self.criteria = criteria or StateCriteria()
        self.settings = settings or DepositSettings(gap_factor=self.classifier.contact_gap_factor)
        self.zone_thickness_m = zone_thickness_m

    def _prepare(self):
        self._rows, self._states, self._regimes = [], [], []
        self._dep_rows, self._dep_states, self._resolved = [], [], []

    def _single_frame(self):
        f = self._frame
        mask = zone_mask(f, self.settings, self.zone_thickness_m)
        fp, fs, n = bound_fractions(f, self.classifier, mask)
        fb = fp + fs if n else float("nan")
        self._rows.append((fp, fs, fb, n))
        known = dlvo_known(f, self.classifier)
        state = self.criteria.classify(fp, fs, n) if known else "unknown"
        self._states.append(state)
        self._regimes.append(self.classifier.regime(f, mask) if known else None)
        dp, ds, nd = bound_fractions(f, self.classifier, find_deposit(f, self.settings).mask)
        self._dep_rows.append((dp, ds, nd))
        dep_state = self.criteria.classify(dp, ds, nd) if known else "unknown"
        self._dep_states.append(dep_state)
        self._resolved.append(resolve_state(state, dep_state))

    def _conclude(self):
        a = np.array(self._rows, dtype=float).reshape(-1, 4)
        r = self.results
        r.f_primary, r.f_secondary, r.f_bound = a[:, 0], a[:, 1], a[:, 2]
        r.n_zone = a[:, 3].astype(int)
        r.state = np.asarray(self._states, dtype=object)
        r.regime_dlvo = np.asarray(self._regimes, dtype=object)
        d = np.array(self._dep_rows, dtype=float).reshape(-1, 3)
        r.deposit_f_primary, r.deposit_f_secondary, r.n_deposit = d[:, 0], d[:, 1], d[:, 2].astype(int)
        r.deposit_state = np.asarray(self._dep_states, dtype=object)
        r.state_resolved = np.asarray([x[0] for x in self._resolved], dtype=object)
        r.state_source = np.asarray([x[1] for x in self._resolved], dtype=object)
        r.threshold = self.criteria.coagulated_fraction
        r.t_c_s, r.t_c_frame = coagulation_time(r.time_s, r.f_primary, r.threshold)
        step_c, _ = coagulation_time(r.step.astype(float), r.f_primary, r.threshold)
        r.t_c_step = step_c


class CoagulationTime(FrameAnalysis):
    """t_c: when the fraction of particles bound in the primary minimum reaches ``threshold``.

    ``population``: "zone" (default; the suspension ahead of the deposit, as SuspensionState) or
    "all" (every particle, deposit included). Results: ``fraction_primary`` (n_frames,),
    ``t_c_s``, ``t_c_step``, ``t_c_frame``, ``threshold``.
    """

    POPULATIONS = ("zone", "all")

    def __init__(self, trajectory, threshold: float = 0.5, population: str = "zone",
                 classifier: BondClassifier | None = None, settings: DepositSettings | None = None,
                 zone_thickness_m: float | None = None, verbose: bool = False, **reader):
        super().__init__(trajectory, verbose=verbose, **reader)
        if not (np.isfinite(threshold) and 0.0 < threshold <= 1.0):
            raise InputError("threshold", threshold, "a fraction in (0, 1]")
        if population not in self.POPULATIONS:
            raise InputError("population", population, f"one of {self.POPULATIONS}")
        self.threshold, self.population = float(threshold), population
        self.classifier = classifier or BondClassifier()
        self.settings = settings or DepositSettings(gap_factor=self.classifier.contact_gap_factor)
        self.zone_thickness_m = zone_thickness_m

    def _prepare(self):
        self._f = []

    def _single_frame(self):
        f = self._frame
        mask = (np.ones(f.n, bool) if self.population == "all"
                else zone_mask(f, self.settings, self.zone_thickness_m))
        self._f.append(bound_fractions(f, self.classifier, mask)[0])

    def _conclude(self):
        r = self.results
        r.fraction_primary = np.asarray(self._f, dtype=float)
        r.threshold = self.threshold
        r.t_c_s, r.t_c_frame = coagulation_time(r.time_s, r.fraction_primary, self.threshold)
        r.t_c_step, _ = coagulation_time(r.step.astype(float), r.fraction_primary, self.threshold)


__all__ = ["SuspensionState", "CoagulationTime", "StateCriteria", "STATES", "zone_mask", "bound_fractions",
           "coagulation_time", "resolve_state"]

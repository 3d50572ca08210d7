"""The coagulation time a scene's chemistry predicts (epd.physics.coagulation_time), for one scene.

What the scene decides: the cathode conditions (pH0, Mg(OH)2, current density, closure, profile) and the zeta
curve; the pair energy is the one the run feels, i.e. the sum of the scene's effects' pair terms cut at the
pair tables' gap cutoff (epd.pair_potential), for two particles of the mean radius (weighted by the size
classes' fractions) in the same state. Without an effect that changes the pH (no electrolysis) the zone keeps
the bulk state: t_c is 0 (no barrier) or +inf.

The zone is where the analysis measures the state: the particles ahead of the deposit. Its distance from
the cathode is taken as the median height of the initial suspension band, y_min + H/2 with
H = scene.region_height_um (count x particle size / (fraction x cross-section)). Drift brings the zone closer
in time, so for t_c below the band's drift time this x makes the prediction late, not early; past a few
tens of ms the Nernst layer (2 sqrt(D t / pi), 154 um at 2 s) is far thicker than the band and x hardly
matters.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from .pair_potential import ParticleState, pair_potential
from .physics.coagulation_time import BARRIER_MIN_KT, predicted_coagulation_time_s
from .physics.electrochem import CathodeConditions
from .scene import Scene, region_height_um

#: default horizon (s): past the paper's slowest class boundary (t_c > 30 s) with margin
HORIZON_S = 60.0


@dataclass(frozen=True)
class PredictedTc:
    """A scene's predicted t_c (s; +inf: the barrier holds to ``horizon_s``), the zone distance (m) it was
    evaluated at, the barrier threshold (kT) and the potential it used."""

    t_c_s: float
    horizon_s: float
    x_zone_m: float
    barrier_min_kT: float
    potential: str

    @property
    def reached(self) -> bool:
        return bool(np.isfinite(self.t_c_s))

    def to_dict(self) -> dict:
        d = asdict(self)
        d["t_c_s"] = self.t_c_s if self.reached else None  # JSON has no inf
        return d


def zone_distance_m(data: dict) -> float:
    """Median height of the initial suspension band above the cathode (m), from the scene dict."""
    return 1e-6 * (data["domain"]["suspension"]["y_min_um"] + 0.5 * region_height_um(data))


def predict_tc(scene: Scene, horizon_s: float = HORIZON_S, x_zone_m: float | None = None) -> PredictedTc:
    """The predicted coagulation time of ``scene`` (see the module docstring)."""
    # the model up to its time step holds the effects, the medium and the pair cutoff, without building tables
    from .deck.model import _model_with_time_step

    model = _model_with_time_step(scene)
    data = model.data
    x = zone_distance_m(data) if x_zone_m is None else float(x_zone_m)
    radius = float(sum(c.radius_m * c.fraction for c in model.classes) / sum(c.fraction for c in model.classes))
    h_cut = model.pair_cutoff.h_used_m if model.pair_cutoff is not None else None
    medium = model.medium
    cond = model.conditions
    assert isinstance(cond, CathodeConditions)  # the model types it loosely
    if not any(e.ph_range(cond, data["process"]["duration_s"], 1.0) is not None for e in model.effects):
        cond = replace(cond, current_density_A_m2=0.0)  # nothing changes the pH: the bulk state throughout

    def energy(h, zeta_V, kappa_per_m):
        s = ParticleState(radius, zeta_V, kappa_per_m)
        return pair_potential(model.pair_effects, s, s, medium, h_cut).energy(h)

    t_c = float(predicted_coagulation_time_s(cond, model.zeta_curve, x, horizon_s, energy,
                                             medium.temperature_K, medium.h_min_m))
    pot = pair_potential(model.pair_effects, ParticleState(radius, 0.0, model.bulk_kappa),
                         ParticleState(radius, 0.0, model.bulk_kappa), medium, h_cut).describe()
    return PredictedTc(t_c, float(horizon_s), x, BARRIER_MIN_KT, pot)


def predict_tc_binned(scene: Scene, horizon_s: float = HORIZON_S, x_zone_m: float | None = None) -> float:
    """t_c (s; +inf beyond ``horizon_s``) as the run's state bins see the chemistry (``numerics.state_bins``).

    The run gives each particle the (zeta, kappa) of the pH bin it is in, not the continuous state; so its zone
    loses the barrier when its pH (rising monotonically with t) enters the first bin whose felt landscape has
    no effective barrier (the same 10 kT). That time, the brentq root in sqrt(t) of pH(x, t) = the bin's lower
    edge, is what the simulation can at best show; the bins span the pH the run reaches within its duration,
    so this is meant for times within it (validation), :func:`predict_tc` for beyond.
    """
    import math

    from scipy.optimize import brentq

    from .deck.model import _model_with_time_step
    from .pair_potential import felt_landscape
    from .physics.electrochem import local_state

    model = _model_with_time_step(scene)
    x = zone_distance_m(model.data) if x_zone_m is None else float(x_zone_m)
    cond = model.conditions
    edges = np.asarray(model.bin_edges, dtype=float)

    def ph(t: float) -> float:
        return float(local_state(cond, x, t).pH)

    b0 = int(np.searchsorted(edges[1:-1], ph(0.0), side="right"))
    s_max = math.sqrt(horizon_s)
    for b in range(b0, len(model.bins)):
        t = model.type_id(b, 1)
        if felt_landscape(model.felt_pair(t, t), model.medium.kT).effective_barrier:
            continue
        if b == b0:
            return 0.0
        if ph(horizon_s) < edges[b]:
            return math.inf
        edge = float(edges[b])
        s = brentq(lambda s, e=edge: ph(s * s) - e, 0.0, s_max, xtol=1e-9 * s_max)
        return float(s * s)
    return math.inf

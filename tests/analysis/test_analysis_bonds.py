"""DLVO bond classification (epd.analysis.bonds) on pairs at known gaps, for the paper's three
landscapes at psi = 35 mV, a = 420 nm (shared/physics.md): 1/kappa = 38 nm (barrier ~ 370 kT,
no secondary well), 10 nm (secondary minimum ~ -3.9 kT near 60 nm), 2.7 nm (no effective barrier)."""

import numpy as np
import pytest
from analysis_synthetic import A

from epd.analysis import BondClassifier, Frame, Interaction
from epd.analysis.bonds import NONE, PRIMARY, SECONDARY
from epd.constants import K_B
from epd.errors import InputError
from epd.physics.dlvo import dlvo_energy

GAPS = np.array([0.0, 2e-9, 8.8e-9, 60e-9, 100e-9, 150e-9, 190e-9])


def _pairs(gaps, columns=None, debye=10e-9):
    """Pairs of particles side by side in x, far from each other and from the walls."""
    pos = []
    for k, h in enumerate(gaps):
        y = 10 * A + 4 * A * k
        pos += [(5 * A, y), (5 * A + 2 * A + h, y)]
    inter = Interaction(zeta_V=0.035, kappa_per_m=1 / debye, source="test")
    return Frame.from_arrays(np.array(pos), A, [0, 0], [40 * A, 10 * A + 4 * A * len(gaps) + 10 * A],
                             interaction=inter, columns=columns or {})


def _kinds(frame, **kw):
    b = BondClassifier(**kw).classify(frame)
    out = {}
    for i, j, k, e, h in zip(b.i, b.j, b.kind, b.energy_kT, b.h_m):
        if j == i + 1 and i % 2 == 0:
            out[i // 2] = (int(k), float(e), float(h))
    return out


@pytest.mark.parametrize("debye,expected", [
    (38e-9, [PRIMARY, NONE, NONE, NONE, NONE, NONE, NONE]),
    (10e-9, [PRIMARY, NONE, NONE, SECONDARY, SECONDARY, SECONDARY, NONE]),
    (2.7e-9, [PRIMARY, PRIMARY, PRIMARY, PRIMARY, PRIMARY, NONE, NONE]),
])
def test_three_landscapes(debye, expected):
    f = _pairs(GAPS, debye=debye)
    got = _kinds(f)
    kinds = [got.get(k, (NONE, None, None))[0] for k in range(len(GAPS))]
    assert kinds == expected, (debye, kinds)
    kT = K_B * 298.0
    for _, e, h in got.values():  # energies are the lead's dlvo_energy at the measured gap
        assert e == pytest.approx(dlvo_energy(h, A, A, 0.035, 0.035, 1 / debye) / kT, rel=1e-4, abs=1e-3)


def test_per_atom_columns_override_the_bulk_values():
    n = 2 * len(GAPS)
    # bulk says 10 nm (secondary at 60 nm); the per-atom columns say 2.7 nm everywhere -> primary
    cols = {"d_zeta_V": np.full(n, 0.035), "d_kappa_per_m": np.full(n, 1 / 2.7e-9)}
    got = _kinds(_pairs(GAPS, columns=cols, debye=10e-9))
    assert got[3][0] == PRIMARY
    # opposite charges (one particle past the IEP) attract: no barrier at all -> primary at contact range
    cols = {"d_zeta_V": np.tile([0.035, -0.012], len(GAPS)), "d_kappa_per_m": np.full(n, 1 / 38e-9)}
    got = _kinds(_pairs(GAPS, columns=cols, debye=38e-9))
    assert got[0][0] == PRIMARY and got[3][0] == PRIMARY


def test_bound_threshold_and_search_range():
    f = _pairs(GAPS, debye=10e-9)
    assert _kinds(f, bound_kT=3.0)[4][0] == NONE  # -2.3 kT at 100 nm is not bound at 3 kT
    b = BondClassifier(search_gap_m=50e-9).classify(f)
    assert b.h_m.max() <= 50e-9 + 1e-12
    assert b.particle_kind().tolist()[:2] == [PRIMARY, PRIMARY]


def test_settings_are_checked():
    with pytest.raises(InputError, match="bound_kT"):
        BondClassifier(bound_kT=-1)
    with pytest.raises(InputError, match="search_gap_m"):
        BondClassifier(search_gap_m=0.0)


def test_the_classifier_uses_the_runs_cutoff_and_says_which_potential():
    """A run's interaction (pair effects, cutoff) gives the felt energy; a foreign dump is judged uncut, and says so."""
    from epd.analysis.bonds import felt_potential, potential_description
    from epd.pair_potential import ParticleState

    foreign = Interaction(zeta_V=0.035, kappa_per_m=1e8, source="defaults")
    run = Interaction(zeta_V=0.035, kappa_per_m=1e8, source="run.json", cutoff_h_m=537e-9,
                      pair_effects=(("van_der_waals", ()), ("double_layer", ())))
    assert "not cut" in potential_description(foreign) and "assumed" in potential_description(foreign)
    assert "537 nm" in potential_description(run) and "the run's pair effects" in potential_description(run)
    assert foreign.to_dict()["potential"] == potential_description(foreign)
    s = ParticleState(A, 0.035, 1e8)
    kT = K_B * run.temperature_K
    h = np.array([60e-9, 300e-9, 600e-9])
    e_run = felt_potential(run, s, s).energy(h) / kT
    e_ideal = dlvo_energy(h, A, A, 0.035, 0.035, 1e8, run.hamaker_J, run.eps_r, run.h_min_m) / kT
    assert e_run[2] == 0.0  # beyond the cutoff nothing is felt
    assert e_run[0] - e_ideal[0] == pytest.approx(-e_ideal_at(537e-9, run) / kT, abs=1e-9)
    assert np.allclose(felt_potential(foreign, s, s).energy(h) / kT, e_ideal)


def e_ideal_at(h, it):
    return float(dlvo_energy(h, A, A, 0.035, 0.035, 1e8, it.hamaker_J, it.eps_r, it.h_min_m))


def test_pairs_in_the_secondary_well_are_secondary_when_h_min_is_beyond_the_barrier_peak():
    """1/kappa 7.5 nm, h_min 4 nm (past the barrier peak at 3.69 nm): no primary minimum is reachable, the held
    force is repulsive to contact. A pair in the secondary well (40 nm) is secondary; before, with no barrier
    found, it counted as primary (bound within 0.25 a), and the study's flocculated deposits read "coagulated"."""
    gaps = np.array([0.0, 40e-9, 60e-9])
    pos = []
    for k, h in enumerate(gaps):
        y = 10 * A + 4 * A * k
        pos += [(5 * A, y), (5 * A + 2 * A + h, y)]
    inter = Interaction(zeta_V=0.035, kappa_per_m=1 / 7.5e-9, h_min_m=4e-9, source="test")
    f = Frame.from_arrays(np.array(pos), A, [0, 0], [40 * A, 10 * A + 4 * A * len(gaps) + 10 * A],
                          interaction=inter, columns={})
    got = _kinds(f)
    kinds = [got.get(k, (NONE, None, None))[0] for k in range(len(gaps))]
    assert kinds == [NONE, SECONDARY, SECONDARY], kinds  # contact: +195 kT, not bound

"""The inertial (dem) time step in real LAMMPS: a bonded Hertz pair is stable below the analytic edge of the step
LAMMPS takes (velocity Verlet with the Stokes drag in post_force) and rattles out of contact above it.

The pair: two 420 nm ZrO2 spheres at 8 mM Mg(OH)2 (no barrier: the primary minimum holds them with the vdW force
at h_min, 2.2e-10 N), contact softening 2e-6, no noise. The stiffness comes from the overlap LAMMPS settles at,
through Hertz (physics.contact), so the edge is predicted from what LAMMPS applies, not from the deck's own load.
Before the drag was part of the inertial limit, the contact limit was sqrt(m/k): 1.07 x this pair's edge.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from lammps_helpers import setup_commands

from epd.deck import build_deck
from epd.lammps_runtime import new_lammps
from epd.physics import contact
from epd.scene import SCENES_DIR, scene_from_dict

pytestmark = pytest.mark.lammps

RADIUS_UM = 0.42


def _deck(**numerics):
    d = yaml.safe_load((SCENES_DIR / "two_particles.yaml").read_text())
    d["suspension"]["mg_mM"] = 8.0
    d["particles"]["positions_um"] = [[10.0, 10.0], [10.0 + 2 * RADIUS_UM + 0.002, 10.0]]  # gap 2 nm = h_min
    d["effects"] = ["van_der_waals", "double_layer", "contact", "drag"]
    d["integrator"] = "dem"
    d["numerics"] = {"contact_softening": 2e-6, "h_min_nm": 2.0, "table_inner_overlap": 0.1, **numerics}
    return build_deck(scene_from_dict(d, base_dir=SCENES_DIR))


def _distances_um(deck, folder, settle_steps=3000, samples=200, every=5):
    """Centre distance (um) sampled after ``settle_steps``; None if LAMMPS stopped (a blow-up)."""
    deck.write(folder)
    lmp = new_lammps()
    try:
        lmp.commands_string(setup_commands(deck, folder, periodic=True))
        lmp.command(f"run {settle_steps} post no")
        out = []
        for _ in range(samples):
            lmp.command(f"run {every} post no")
            x = np.array(lmp.numpy.extract_atom("x")[:2, :2])
            out.append(float(np.linalg.norm(x[1] - x[0])))
        return np.array(out)
    except Exception as exc:  # LAMMPS stops with "Pair distance < table inner cutoff"
        print(f"dt {deck.dt_s:.3g} s: LAMMPS stopped: {str(exc)[:120]}")
        return None
    finally:
        lmp.close()


def test_bonded_pair_is_stable_below_the_analytic_edge_and_rattles_above(tmp_path):
    ref = _deck()
    cls = ref._model.classes[0]
    m, gamma = cls.mass, cls.gamma
    # the settled overlap at a small step: the Hertz stiffness LAMMPS applies
    r = _distances_um(_deck(dt_s=2e-8), tmp_path / "settle")
    assert r is not None and np.ptp(r) < 1e-9
    overlap_m = (2 * RADIUS_UM - r.mean()) * 1e-6
    assert overlap_m / (2 * RADIUS_UM * 1e-6) == pytest.approx(ref._model.contact_overlap_frac, rel=0.02)
    e_star = contact.effective_modulus(205e9 * 2e-6, 0.23)
    k = float(contact.hertz_stiffness(overlap_m, e_star, RADIUS_UM * 1e-6 / 2))
    edge = float(contact.inertial_stability_edge(m, k, gamma, 2.0))  # the pair's relative coordinate: 2k
    print(f"k_Hertz {k:.3e} N/m, m/gamma {m / gamma:.3g} s, pair edge {edge:.3g} s = {edge / np.sqrt(m / k):.3f} "
          "sqrt(m/k)")
    assert edge < np.sqrt(m / k)  # the old limit lay beyond the edge

    def run(factor):
        deck = _deck(dt_s=float(f"{factor * edge:.3g}"), allow_unstable_dt=True)
        return _distances_um(deck, tmp_path / f"f{factor}")

    below = run(0.8)
    assert below is not None and np.std(below) < 1e-6  # settled to the pm
    assert below.mean() == pytest.approx(r.mean(), abs=1e-6)
    above = run(1.1)
    print(f"0.8 x edge: sd {np.std(below):.2e} um; 1.1 x edge: "
          f"{'stopped' if above is None else f'sd {np.std(above):.2e} um, max {above.max():.4f} um'}")
    assert above is None or np.std(above) > 1e-3  # out of its 14 nm overlap by nanometres: it rattles


def test_every_preset_keeps_a_bonded_dem_deck_below_the_cluster_edge():
    """Bonded contacts can close-pack: the deck's contact limit is half the cluster mode's edge (6 k in 2D), and
    no preset goes above it (dem limits are hard)."""
    for preset in ("fast", "balanced", "accurate"):
        deck = _deck(preset=preset)
        name = "inertial contact cluster mode 6 k_Hertz, with drag"
        assert name in deck.dt_limits and deck.dt_s <= deck.dt_limits[name]

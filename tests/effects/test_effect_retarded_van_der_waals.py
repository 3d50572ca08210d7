"""Effect retarded_van_der_waals: selectable instead of van_der_waals, summed into the tables, felt as computed."""

import numpy as np
import pytest

from epd.constants import K_B
from epd.deck import build_deck
from epd.errors import InputError
from epd.physics import dlvo
from epd.physics.retardation import retarded_vdw_energy, retarded_vdw_force
from epd.scene import load_scene, scene_from_dict


def _scene(effects):
    d = load_scene("two_particles").to_dict()
    d["effects"] = effects
    return scene_from_dict(d)


def test_alternative_to_van_der_waals():
    with pytest.raises(InputError, match="alternatives"):
        _scene(["van_der_waals", "retarded_van_der_waals", "double_layer", "drag"])


def test_tables_hold_the_retarded_force_and_the_landscape_is_felt():
    deck = build_deck(_scene([{"retarded_van_der_waals": {"wavelength_nm": 100.0}}, "double_layer", "drag"]))
    m = deck._model
    b, a = m.bins[0], m.classes[0].radius_m
    hmin = m.medium.h_min_m
    table = m.tables[0]
    h = np.geomspace(1e-9, 300e-9, 50)
    f_tab = table.interpolate(h * 1e6 + 2 * a * 1e6)[1] * 1e-9  # micro: force 1e-9 N
    f_ref = (retarded_vdw_force(h, a, a, m.data["particles"]["hamaker_J"], 100e-9, hmin)
             + dlvo.edl_force(h, a, a, b.zeta_V, b.zeta_V, b.kappa_per_m, m.data["suspension"]["eps_r"], hmin))
    floor = deck.table_report["force_floor_N"]
    assert np.all(np.abs(f_tab - f_ref) <= 2 * m.data["numerics"]["table_tolerance"] * np.maximum(np.abs(f_ref), floor))
    # a 1/h^2 tail: a shorter cutoff than Hamaker's 1/h (537 nm for these particles)
    assert deck.table_report["cutoff_h_nm"] < 400
    kT = K_B * m.data["suspension"]["temperature_K"]
    land = deck.table_report["felt_landscapes"][0]
    hs = land["secondary_minimum_h_m"]
    v = (retarded_vdw_energy(hs, a, a, m.data["particles"]["hamaker_J"], 100e-9, hmin)
         + dlvo.edl_energy(hs, a, a, b.zeta_V, b.zeta_V, b.kappa_per_m, m.data["suspension"]["eps_r"], hmin)) / kT
    assert land["secondary_minimum_kT"] == pytest.approx(v, abs=0.06)  # felt = analytic to the 0.05 kT cutoff rule

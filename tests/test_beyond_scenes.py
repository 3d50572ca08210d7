"""The beyond-the-paper scenes say what they claim: the integrator twins differ only in the integrator and
its time resolution, dem resolves m/gamma, deposit_3d is 3D and its deposit is several layers thick."""

import math

import pytest

from epd.deck import build_deck
from epd.scene import load_scene, region_height_um


def test_integrator_twins_differ_only_in_the_integrator_and_its_time_resolution():
    b, d = load_scene("integrator_brownian").to_dict(), load_scene("integrator_dem").to_dict()
    assert (b["integrator"], d["integrator"]) == ("brownian", "dem")
    for s in (b, d):
        for k in ("name", "description", "integrator"):
            s.pop(k)
    nb, nd = b.pop("numerics"), d.pop("numerics")
    assert b == d  # particles, suspension, process, domain, effects, outputs
    # the pH state is updated at the same simulated times (every 50 us)
    assert nb["dt_s"] * nb["callback_interval"] == pytest.approx(nd["dt_s"] * nd["callback_interval"], rel=1e-3)
    for k in ("dt_s", "callback_interval"):
        nb.pop(k), nd.pop(k)
    assert nb == nd


def test_dem_twin_resolves_the_momentum_relaxation_time():
    deck = build_deck(load_scene("integrator_dem"))
    c = deck._model.classes[0]
    assert deck.dt_s <= 0.1 * c.mass / c.gamma * 1.0001  # m/gamma = 0.23 us


def test_deposit_3d_is_several_layers_thick():
    s = load_scene("deposit_3d").to_dict()
    assert s["domain"]["dimension"] == 3
    a_um = s["particles"]["radius_nm"] * 1e-3
    lx, _, lz = s["domain"]["size_um"]
    # solid volume over the cross-section at random close packing (0.64) or at the measured 0.51
    solid = s["particles"]["count"] * 4 / 3 * math.pi * a_um**3
    layers = solid / (0.64 * lx * lz) / (2 * a_um)
    assert layers >= 4.0  # >= 4 diameters even at random close packing (measured: 5.7 at 0.51)
    assert region_height_um(s) < s["domain"]["size_um"][1] / 2

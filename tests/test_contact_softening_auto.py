"""numerics.contact_softening: auto -- the softest modulus whose Hertz overlap under the scene's largest load
stays within numerics.contact_overlap_max x the smallest radius (epd.effects.contact, epd.physics.contact)."""

from __future__ import annotations

import copy

import pytest
import yaml

from epd.deck import build_deck, time_step_plan
from epd.errors import InputError
from epd.physics import contact
from epd.scene import SCENES_DIR, scene_from_dict


def _scene(name, **numerics):
    d = yaml.safe_load((SCENES_DIR / f"{name}.yaml").read_text())
    d = copy.deepcopy(d)
    d["particles"]["count"] = 30
    d["domain"]["size_um"] = [12.0, 16.0]
    d["process"]["duration_s"] = 0.001
    d["numerics"].update(numerics)
    return scene_from_dict(d, base_dir=SCENES_DIR)


@pytest.mark.parametrize("name", ["paper_coagulated", "paper_stable"])
def test_auto_softening_overlaps_exactly_the_bound_under_the_largest_load(name):
    deck = build_deck(_scene(name, contact_softening="auto"))
    ch = deck.model_choices["contact"]
    a = 420e-9
    assert ch["softening_rule"] == "auto" and ch["overlap_bound_m"] == pytest.approx(0.01 * a, rel=1e-12)
    # Hertz (the pair: R* = a/2) at the softened modulus under the recorded load gives the bound
    E = 205e9 * ch["softening"]
    delta = contact.hertz_overlap_for_force(ch["load_N"], contact.effective_modulus(E, 0.23), a / 2)
    assert delta == pytest.approx(0.01 * a, rel=1e-9)
    assert ch["overlap_m"] == pytest.approx(0.01 * a, rel=1e-9)
    head = [line for line in deck.setup.splitlines() if line.startswith("# CONTACT SOFTENING: auto")]
    assert len(head) == 1 and "4.2 nm" in head[0] and f"{ch['softening']:.3g}" in head[0]


def test_auto_softening_follows_the_load_and_the_bound():
    coag = build_deck(_scene("paper_coagulated", contact_softening="auto")).model_choices["contact"]
    stable = build_deck(_scene("paper_stable", contact_softening="auto")).model_choices["contact"]
    # coagulated contacts carry the DLVO attraction held at h_min (2e-10 N), stable ones the push (1e-12 N):
    # s ~ F at a fixed overlap
    assert coag["load_N"] / stable["load_N"] > 100
    assert coag["softening"] / stable["softening"] == pytest.approx(coag["load_N"] / stable["load_N"], rel=1e-9)
    # half the bound: 2^1.5 the modulus
    half = build_deck(_scene("paper_coagulated", contact_softening="auto", contact_overlap_max=0.005))
    assert half.model_choices["contact"]["softening"] == pytest.approx(2**1.5 * coag["softening"], rel=1e-9)


def test_the_time_step_follows_from_the_auto_modulus_as_from_an_explicit_one():
    auto = build_deck(_scene("paper_coagulated", contact_softening="auto"))
    s = auto.model_choices["contact"]["softening"]
    explicit = build_deck(_scene("paper_coagulated", contact_softening=s))
    assert auto.dt_s == explicit.dt_s and auto.dt_limits == pytest.approx(explicit.dt_limits, rel=1e-9)
    assert time_step_plan(_scene("paper_coagulated", contact_softening="auto"))[0] == auto.dt_s
    assert explicit.model_choices["contact"]["softening_rule"] == "explicit"
    assert explicit.model_choices["contact"]["overlap_m"] == pytest.approx(0.01 * 420e-9, rel=1e-6)


def test_bad_values_are_refused_naming_the_key():
    with pytest.raises(InputError, match="numerics.contact_softening"):
        _scene("paper_coagulated", contact_softening="soft")
    with pytest.raises(InputError, match="numerics.contact_overlap_max"):
        _scene("paper_coagulated", contact_overlap_max=0.5)

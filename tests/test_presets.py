"""numerics.preset: defaults for the numerics keys a scene does not set; absent = unchanged scenes."""

from __future__ import annotations

from pathlib import Path

import pytest

from epd.errors import InputError
from epd.presets import PRESETS
from epd.scene import SCHEMA, load_scene, scene_from_dict, shipped_scenes

REPO = Path(__file__).resolve().parents[1]


def _raw(**numerics):
    d = load_scene("paper_stable").to_dict()
    d["numerics"] = numerics
    return d


def test_without_preset_scenes_and_hashes_are_unchanged():
    for name in shipped_scenes():
        s = load_scene(name)
        assert "preset" not in s.data["numerics"]
    a = scene_from_dict(_raw())
    b = scene_from_dict(_raw(preset=None))
    assert a.sha256 == b.sha256 and "preset" not in a.data["numerics"]


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_preset_fills_unset_keys_and_explicit_keys_win(name):
    s = scene_from_dict(_raw(preset=name, callback_interval=7))
    num = s.data["numerics"]
    assert num["preset"] == name
    for key, value in PRESETS[name].items():
        assert num[key] == (7 if key == "callback_interval" else value)
    untouched = set(SCHEMA["numerics"]) - set(PRESETS[name]) - {"preset", "callback_interval"}
    plain = scene_from_dict(_raw(callback_interval=7)).data["numerics"]
    for key in untouched:
        assert num[key] == plain[key]
    # re-validating the canonical dict (run folders store it) gives the same scene
    assert scene_from_dict(s.to_dict()).sha256 == s.sha256


def test_presets_are_ordered_by_resolution_and_valid():
    acc, bal, fast = PRESETS["accurate"], PRESETS["balanced"], PRESETS["fast"]
    assert acc["dt_safety"] <= bal["dt_safety"] <= fast["dt_safety"]
    assert acc["table_tolerance"] <= bal["table_tolerance"] <= fast["table_tolerance"]
    assert acc["state_bins"] >= bal["state_bins"] >= fast["state_bins"]
    assert acc["callback_interval"] <= bal["callback_interval"] <= fast["callback_interval"]
    # the well: balanced resolves it at 0.2/kappa; fast keeps the schema's 0.1/kappa, because with the coarse well
    # its contact limit would bind at 1.38x, which stopped 2 of 24 flocculated runs of the full study
    well = SCHEMA["numerics"]["well_resolution_debye"].default
    assert acc.get("well_resolution_debye", well) == fast.get("well_resolution_debye", well) == well
    assert bal["well_resolution_debye"] == 2 * well
    assert acc != bal != fast
    for p in PRESETS.values():
        for k, v in p.items():
            SCHEMA["numerics"][k].check(k, v)


def test_unknown_preset_is_refused_with_the_key():
    with pytest.raises(InputError, match="numerics.preset"):
        scene_from_dict(_raw(preset="ultra"))


@pytest.mark.lammps
def test_fast_preset_deck_builds_with_fewer_tables(tmp_path):
    from epd.run import build_scene_deck

    fast = build_scene_deck(scene_from_dict(_raw(preset="fast")))
    bal = build_scene_deck(scene_from_dict(_raw(preset="balanced")))
    acc = build_scene_deck(scene_from_dict(_raw(preset="accurate")))
    assert acc.callback.every == 10 and bal.callback.every == fast.callback.every == 100
    assert acc.dt_s < bal.dt_s
    assert sum(map(len, fast.files.values())) < sum(map(len, bal.files.values()))


def test_dt_safety_is_bounded_below_explicit_eulers_stability_limit():
    scene_from_dict(_raw(dt_safety=1.8))
    with pytest.raises(InputError) as err:
        scene_from_dict(_raw(dt_safety=1.9))
    assert "numerics.dt_safety" in str(err.value) and "1.8" in str(err.value)


def test_fast_preset_goes_beyond_the_accuracy_limit_and_says_so():
    """paper_stable (primary minimum behind a 324 kT barrier): the unbonded contact limit gamma/k binds and is soft
    but capped at 1.4x (SOFT_CONTACT_SAFETY_MAX: 1.8x of it blew up deposits in the full study), so fast takes 1.4x
    it and balanced its own 1.2x; the header and Deck.warnings (run.json) say so, naming the preset (and the cap)."""
    from epd.deck import build_deck
    from epd.effects.contact import SOFT_CONTACT_SAFETY_MAX

    acc = build_deck(scene_from_dict(_raw(preset="accurate")))
    limit = acc.dt_limit_s
    assert SOFT_CONTACT_SAFETY_MAX == 1.4 and "overdamped contact gamma/k_Hertz" in acc.dt_limits
    for name, dt_safety, factor in (("fast", 1.8, 1.4), ("balanced", 1.2, 1.2)):
        deck = build_deck(scene_from_dict(_raw(preset=name)))
        assert deck.dt_limit_s == pytest.approx(limit, rel=1e-3)
        assert limit < deck.dt_s <= factor * limit and deck.dt_s >= 0.97 * factor * limit
        w = [w for w in deck.warnings if w.startswith("TIME STEP BEYOND THE ACCURACY LIMIT")]
        assert len(w) == 1 and f"numerics.dt_safety {dt_safety:g} (preset {name})" in w[0]
        assert "# WARNING: TIME STEP BEYOND THE ACCURACY LIMIT" in deck.text()
        capped = "numerics.dt_safety 1.8 capped at 1.4 x the overdamped contact gamma/k_Hertz limit"
        assert (capped in deck.text()) == (name == "fast")
    assert acc.dt_s <= 0.5 * limit and not acc.warnings


def test_the_contact_cap_leaves_the_other_limits_at_dt_safety():
    """paper_flocculated at fast: dt = min(1.8 x the DLVO well resolution, 1.4 x the contact limit). As shipped the
    capped contact binds (and the header says so); with a contact half as stiff the well binds and takes the
    full 1.8x."""
    from epd.deck import build_deck

    d = load_scene("paper_flocculated").to_dict()
    d["numerics"] = {k: v for k, v in d["numerics"].items() if k not in PRESETS["fast"]} | {"preset": "fast"}
    for softening, binds in ((d["numerics"]["contact_softening"], "contact"), (d["numerics"]["contact_softening"] / 2, "well")):
        deck = build_deck(scene_from_dict({**d, "numerics": {**d["numerics"], "contact_softening": softening}}))
        well = min(v for k, v in deck.dt_limits.items() if k.startswith("DLVO well resolution"))
        contact_limit = deck.dt_limits["overdamped contact gamma/k_Hertz"]
        expect = min(1.8 * well, 1.4 * contact_limit)
        assert (1.4 * contact_limit < 1.8 * well) == (binds == "contact")
        assert 0.97 * expect <= deck.dt_s <= expect
        assert ("numerics.dt_safety 1.8 capped at 1.4 x the overdamped contact" in deck.text()) == (binds == "contact")


def test_explicit_dt_up_to_the_bound_is_accepted_with_the_warning_and_beyond_refused():
    """An explicit dt_s obeys the caps dt_safety does: on this contact-bound scene 1.4x the unbonded contact limit
    (SOFT_CONTACT_SAFETY_MAX), not DT_SAFETY_MAX's 1.8x; the refusal names the cap and the limit."""
    from epd.deck import build_deck

    base = build_deck(scene_from_dict(_raw()))
    limit = base.dt_limit_s
    assert min(base.dt_limits, key=base.dt_limits.get) == "overdamped contact gamma/k_Hertz"
    deck = build_deck(scene_from_dict(_raw(dt_s=1.3 * limit)))
    assert any("TIME STEP BEYOND THE ACCURACY LIMIT" in w and "numerics.dt_s" in w for w in deck.warnings)
    for factor in (1.5, 1.9):
        with pytest.raises(InputError) as err:
            build_deck(scene_from_dict(_raw(dt_s=factor * limit)))
        msg = str(err.value)
        assert msg.startswith("numerics.dt_s:") and "\n" not in msg
        assert f"<= {1.4 * limit:.3g} s (1.4 x the limit {limit:.3g} s, overdamped contact gamma/k_Hertz)" in msg


def test_a_reachable_primary_minimum_caps_dt_safety_at_the_contact_limit():
    """paper_coagulated (no barrier): the contact is loaded by the DLVO attraction and rattles out of its well
    above the pair's gamma/k (tests/test_well_resolution.py), a close-packed cluster above a third of it
    (tests/test_contact_network.py), so no preset takes dt beyond the cluster limit."""
    from epd.deck import build_deck

    d = load_scene("paper_coagulated").to_dict()
    base = build_deck(load_scene("paper_coagulated"))
    for name in ("fast", "balanced"):
        d["numerics"] = {k: v for k, v in d["numerics"].items() if k != "dt_safety"} | {"preset": name}
        deck = build_deck(scene_from_dict(d))
        assert deck.dt_s == base.dt_s == pytest.approx(3.8e-8)
        assert "capped at 1 x the overdamped contact cluster 2 gamma/(6 k_Hertz) limit" in deck.text()
        assert not any("BEYOND" in w for w in deck.warnings)


def test_an_inertial_integrator_takes_no_preset_beyond_its_limits():
    """The margin above 1x is measured for overdamped Euler only; with integrator dem every limit is hard (before
    the inertial limits included the drag, the tiny dem scene blew up at step 6 at preset fast). An explicit
    dt_s above is refused."""
    from epd.deck import build_deck

    d = load_scene("paper_stable").to_dict()
    d["integrator"] = {"style": "dem"}
    d["numerics"] = {k: v for k, v in d["numerics"].items() if k != "dt_safety"}
    base = build_deck(scene_from_dict(d))
    for name in ("fast", "balanced"):
        deck = build_deck(scene_from_dict({**d, "numerics": {**d["numerics"], "preset": name}}))
        assert 0.9 * deck.dt_limit_s <= deck.dt_s <= deck.dt_limit_s == base.dt_limit_s  # 2 digits, rounded down
        assert "the margin above 1x is measured for the overdamped integrator only" in deck.text()
        assert not any("BEYOND" in w for w in deck.warnings)
    with pytest.raises(InputError, match="numerics.dt_s"):
        build_deck(scene_from_dict({**d, "numerics": {**d["numerics"], "dt_s": 1.2 * base.dt_limit_s}}))


def test_the_failure_message_names_dt_and_its_origin():
    from epd.run.diagnosis import diagnose

    msg = diagnose(dt_s=9.8e-7, limit_s=5.457e-7, good=None, initial=None, now=None, box=None, first_chunk=False,
                   message="Pair distance < table inner cutoff", dt_origin="numerics.dt_safety 1.8 (preset fast)")
    assert msg.startswith("time step too large for the stiffest interaction: limit 5.46e-07 s, dt = 9.8e-07 s "
                          "(numerics.dt_safety 1.8 (preset fast)) = 1.8 x the limit; try 2.73e-07 s")



def test_the_user_guides_preset_table_is_the_code():
    """docs/guide/presets.md tabulates every preset's values: they are PRESETS' (the schema default where a
    preset leaves a key out)."""
    page = (REPO / "docs" / "guide" / "presets.md").read_text()
    lines = [ln for ln in page.splitlines() if ln.startswith("| ")]
    keys = [c.strip() for c in lines[0].split("|")[2:-1]]
    assert keys == ["dt_safety", "well_resolution_debye", "table_tolerance", "state_bins", "callback_interval"]
    table = {}
    for ln in lines[1:]:
        name, *cells = [c.strip() for c in ln.split("|")[1:-1]]
        table[name] = dict(zip(keys, map(float, cells)))
    assert set(table) == set(PRESETS)
    for name, values in table.items():
        for key, value in values.items():
            assert value == PRESETS[name].get(key, SCHEMA["numerics"][key].default), (name, key)

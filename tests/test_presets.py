"""numerics.preset: defaults for the numerics keys a scene does not set; absent = unchanged scenes."""

from __future__ import annotations

import pytest

from epd.errors import InputError
from epd.presets import PRESETS, PROVISIONAL
from epd.scene import SCHEMA, load_scene, scene_from_dict, shipped_scenes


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
    assert acc != bal != fast
    for p in PRESETS.values():
        for k, v in p.items():
            SCHEMA["numerics"][k].check(k, v)
    assert isinstance(PROVISIONAL, bool)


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

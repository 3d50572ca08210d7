"""Scene validation: defaults, canonical hash, round trip, and bad scenes refused with key path and range."""

import pytest
import yaml

from epd.errors import InputError
from epd.scene import load_scene, scene_from_dict, scene_reference_markdown, shipped_scenes


def test_defaults_and_hash_are_stable():
    s1 = scene_from_dict({"name": "x"})
    s2 = scene_from_dict({"name": "x", "particles": {"count": 300}})
    assert s1.sha256 == s2.sha256 and len(s1.sha256) == 64
    d = s1.to_dict()
    assert d["particles"]["radius_nm"] == pytest.approx(420.0)
    assert d["suspension"]["eps_r"] == 78.0 and d["numerics"]["dt_s"] == "auto"
    # to_dict() is itself a valid scene (the run driver stores and reloads it)
    assert scene_from_dict(yaml.safe_load(yaml.safe_dump(d))).sha256 == s1.sha256


@pytest.mark.parametrize("name", shipped_scenes())
def test_shipped_scenes_load(name):
    assert load_scene(name).name == name


BAD = [
    ({"name": "x", "numerics": {"dt_s": -1.0}}, "numerics.dt_s", "1e-15"),
    ({"name": "x", "numerics": {"dt_s": "fast"}}, "numerics.dt_s", "'auto'"),
    ({"name": "x", "particles": {"count": 2.5}}, "particles.count", "integer"),
    ({"name": "x", "particles": {"colour": "red"}}, "particles.colour", "unknown key"),
    ({"name": "x", "bogus": 1}, "bogus", "unknown key"),
    ({"name": "x; shell rm -rf /"}, "name", "[A-Za-z0-9_-]"),
    ({"name": "x", "suspension": {"ph0": 15}}, "suspension.ph0", "<= 13"),
    ({"name": "x", "suspension": {"temperature_K": "hot"}}, "suspension.temperature_K", "250"),
    ({"name": "x", "domain": {"dimension": 4}}, "domain.dimension", "<= 3"),
    ({"name": "x", "domain": {"size_um": [10, 10, 10]}}, "domain.size_um", "2 numbers"),
    ({"name": "x", "effects": ["magnetism"]}, "effects[0]", "van_der_waals"),
    ({"name": "x", "effects": ["drift"]}, "effects", "needs effect 'drag'"),
    ({"name": "x", "integrator": "verlet"}, "integrator.style", "'brownian'"),
    ({"name": "x", "particles": {"size_classes": [{"radius_nm": 400, "fraction": 0.5}]}},
     "particles.size_classes", "sum to 1"),
    ({"name": "x", "domain": {"suspension": {"fraction": 0.9}}}, "domain.suspension.fraction", "0.5"),
    ({"name": "x", "outputs": {"dump_interval_s": 0}}, "outputs.dump_interval_s", "0 < x"),
    ({"name": "x", "numerics": {"state_bins": 0}}, "numerics.state_bins", "1 <= x <= 64"),
    ({"name": "x", "effects": [{"gravity": {"g_m_s2": True}}], "integrator": "dem"}, "effects.gravity.g_m_s2", "number"),
    ({"name": "x", "particles": {"zeta_csv": "/no/such.csv"}}, "particles.zeta_csv", "existing CSV"),
    ({"name": "x", "description": "a\nb"}, "description", "one line"),
    # the callback applies the local field j/sigma: a given drift field would be ignored, not felt
    ({"name": "x", "effects": ["van_der_waals", "double_layer", "contact", "drag", "brownian",
                               {"drift": {"field_V_m": 500.0}}, "electrolysis", "electrode"]},
     "effects.drift.field_V_m", "'auto' with effect electrolysis"),
    ({"name": "x", "particles": {"count": 1000}, "domain": {"size_um": [10, 10]}}, "domain.suspension.fraction",
     "fits"),
]


@pytest.mark.parametrize(("raw", "key", "allowed"), BAD, ids=[b[1] + "-" + str(i) for i, b in enumerate(BAD)])
def test_bad_scene_is_refused_with_key_and_range(raw, key, allowed):
    with pytest.raises(InputError) as exc:
        scene_from_dict(raw)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(key + ":"), msg
    assert allowed in msg, msg


def test_bad_yaml_file(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("name: [unclosed\n")
    with pytest.raises(InputError, match="valid YAML"):
        load_scene(p)
    p.write_text("name: x\nnumerics: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(InputError):  # safe_load refuses Python tags
        load_scene(p)


def test_docs_scenes_md_in_sync(repo_root):
    assert (repo_root / "docs" / "scenes.md").read_text() == scene_reference_markdown(), \
        "regenerate: python -c 'from epd.scene import scene_reference_markdown as f; print(f(), end=\"\")' > docs/scenes.md"

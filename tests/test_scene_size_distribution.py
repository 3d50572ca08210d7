"""particles.size_distribution: a log-normal number distribution of radii, as equal-probability classes."""

import math
from statistics import NormalDist

import numpy as np
import pytest
import yaml

from epd.deck import build_deck
from epd.errors import InputError
from epd.scene import load_scene, lognormal_size_classes, scene_from_dict


@pytest.mark.parametrize("gsd,k", [(1.05, 2), (1.2, 4), (1.2, 8), (1.5, 6)])
def test_classes_have_equal_counts_and_keep_the_mean_volume(gsd, k):
    cl = lognormal_size_classes(420.0, gsd, k)
    assert len(cl) == k and all(c["fraction"] == pytest.approx(1 / k, abs=1e-15) for c in cl)
    r = np.array([c["radius_nm"] for c in cl])
    assert np.all(np.diff(r) > 0)
    sigma = math.log(gsd)
    # E[a^3] of the log-normal: median^3 exp(9 sigma^2 / 2); radii are rounded to 1e-3 nm
    assert np.mean(r**3) == pytest.approx(420.0**3 * math.exp(4.5 * sigma**2), rel=2e-5)
    # each class radius lies inside its own quantile range
    nd = NormalDist(math.log(420.0), sigma)
    edges = [0.0] + [math.exp(nd.inv_cdf(q / k)) for q in range(1, k)] + [math.inf]
    assert all(edges[i] < r[i] < edges[i + 1] for i in range(k))


def test_classes_against_monte_carlo():
    """The volume-mean radius of each quantile class, sampled from 2e6 log-normal radii."""
    rng = np.random.default_rng(3)
    a = np.sort(np.exp(rng.normal(math.log(420.0), math.log(1.2), 2_000_000)))
    mc = [np.mean(c**3) ** (1 / 3) for c in np.array_split(a, 4)]
    r = [c["radius_nm"] for c in lognormal_size_classes(420.0, 1.2, 4)]
    np.testing.assert_allclose(r, mc, rtol=2e-3)


def test_scene_with_a_distribution_round_trips_and_builds_equal_class_counts():
    raw = {"name": "p", "particles": {"count": 203, "size_distribution": {"median_nm": 420, "geometric_sd": 1.2}},
           "effects": ["drag", "brownian"], "domain": {"size_um": [60.0, 60.0]}}
    s = scene_from_dict(raw)
    d = s.to_dict()
    assert d["particles"]["size_distribution"] == {"median_nm": 420.0, "geometric_sd": 1.2, "classes": 4}
    assert [c["fraction"] for c in d["particles"]["size_classes"]] == [0.25] * 4
    assert scene_from_dict(yaml.safe_load(yaml.safe_dump(d))).sha256 == s.sha256
    # a scene without the key keeps its canonical form (and so its sha256)
    assert "size_distribution" not in scene_from_dict({"name": "x"}).to_dict()["particles"]
    deck = build_deck(s)
    counts = np.bincount(deck._model.particle_class, minlength=4)
    assert counts.sum() == 203 and counts.max() - counts.min() <= 3  # floor(203/4) each, the rest to one class
    assert sorted(c.radius_m * 1e9 for c in deck._model.classes) == pytest.approx(
        [c["radius_nm"] for c in d["particles"]["size_classes"]])


def test_shipped_polydisperse_scene_states_its_width():
    d = load_scene("polydisperse").to_dict()["particles"]
    assert d["size_distribution"]["geometric_sd"] == 1.2 and len(d["size_classes"]) == 4


BAD = [
    ({"median_nm": 420}, "particles.size_distribution.geometric_sd", "(required)"),
    ({"geometric_sd": 1.2}, "particles.size_distribution.median_nm", "(required)"),
    ({"median_nm": 420, "geometric_sd": 1.0}, "particles.size_distribution.geometric_sd", "1 < x <= 3"),
    ({"median_nm": 420, "geometric_sd": 1.2, "classes": 9}, "particles.size_distribution.classes", "2 <= x <= 8"),
    ({"median_nm": 420, "geometric_sd": 1.2, "classes": 1}, "particles.size_distribution.classes", "2 <= x <= 8"),
    ({"median_nm": 420, "geometric_sd": 1.2, "width": 2}, "particles.size_distribution.width", "unknown key"),
    ({"median_nm": 12, "geometric_sd": 2.5}, "particles.size_distribution.geometric_sd", "stay in 10..100000 nm"),
    ({"median_nm": 90000, "geometric_sd": 2.5}, "particles.size_distribution.geometric_sd", "they span"),
    ({"median_nm": "big", "geometric_sd": 1.2}, "particles.size_distribution.median_nm", "number"),
    ([420, 1.2], "particles.size_distribution", "mapping"),
]


@pytest.mark.parametrize(("sd", "key", "allowed"), BAD, ids=[f"{b[1]}-{i}" for i, b in enumerate(BAD)])
def test_bad_distribution_is_refused_with_key_and_range(sd, key, allowed):
    with pytest.raises(InputError) as exc:
        scene_from_dict({"name": "x", "particles": {"size_distribution": sd}})
    msg = str(exc.value)
    assert msg.startswith(key + ":") and allowed in msg and "\n" not in msg, msg


def test_distribution_and_classes_together_are_refused():
    with pytest.raises(InputError, match="^particles.size_distribution: .*not both"):
        scene_from_dict({"name": "x", "particles": {"size_distribution": {"median_nm": 420, "geometric_sd": 1.2},
                                                    "size_classes": [{"radius_nm": 420, "fraction": 1.0}]}})

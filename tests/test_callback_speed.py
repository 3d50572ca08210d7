"""The fast callback path (state table, cached views, serial ghost copy) gives the exact path's results.

The reference is the exact chain (StateHandler.state_exact = the code before the speed-up); the table's
stated tolerance is 1e-10 in pH and 1e-9 relative (epd.physics.state_lookup). Speed itself is measured
in benchmarks/bench_callback.py, never asserted here.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from epd.run import build_scene_deck, run_deck
from epd.scene import load_scene, scene_from_dict


def _scene(count=40, effects=None, **numerics):
    d = load_scene("paper_stable").to_dict()
    d["particles"]["count"] = count
    d["domain"]["size_um"] = [12.0, 30.0]
    if effects is not None:
        d["effects"] = effects
    d["numerics"].update(numerics)
    return scene_from_dict(d)


def test_handler_state_matches_the_exact_chain():
    deck = build_scene_deck(_scene(state_bins=16))
    h = deck.callback.handlers[0]
    rng = np.random.default_rng(3)
    y = rng.uniform(0, 30e-6, 3000)
    r = np.full(len(y), 420e-9)
    for t in (0.0, 0.01, 0.5, 2.0):
        fast, exact = h.state(y, t, r), h.state_exact(y, t, r)
        typ, q, ph, zeta, kappa = fast
        assert np.max(np.abs(ph - exact[2])) <= 1e-10
        edge_dist = np.min(np.abs(exact[2][:, None] - h.edges[None, :]), axis=1)
        same = typ == exact[0]
        assert np.all(same | (edge_dist < 1e-9))  # a type differs only for a pH within 1e-9 of a bin edge
        for a, b in ((q, exact[1]), (zeta, exact[3]), (kappa, exact[4])):
            assert np.max(np.abs(a - b) / (np.abs(b) + np.max(np.abs(b)))) <= 2e-9


@pytest.mark.lammps
def test_run_with_table_equals_run_with_exact_chain(tmp_path):
    # no noise: the two runs differ only by the table's interpolation error
    effects = ["van_der_waals", "double_layer", "contact", "drag", "drift", "electrolysis", "electrode"]
    deck = build_scene_deck(_scene(effects=effects, callback_interval=10))
    h = deck.callback.handlers[0]
    exact = type(h).__new__(type(h))
    exact.__dict__.update(h.__dict__)
    exact.state = exact.state_exact
    deck_exact = dataclasses.replace(deck, callback=dataclasses.replace(deck.callback, handlers=(exact,)))
    a = run_deck(deck, tmp_path / "fast", steps=3000, progress=False, comm=None)
    b = run_deck(deck_exact, tmp_path / "exact", steps=3000, progress=False, comm=None)
    assert np.array_equal(a.final["type"], b.final["type"])
    assert np.max(np.abs(a.final["x"] - b.final["x"])) <= 1e-9  # um
    assert np.max(np.abs(a.final["q"] - b.final["q"])) <= 1e-8 * np.max(np.abs(b.final["q"]))
    assert a.callback["calls"] == b.callback["calls"] > 0

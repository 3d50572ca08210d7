"""Deck generation: styles per effect, layout, time-step checks, placement, hard cases."""

import math
import re

import numpy as np
import pytest

from epd.deck import build_deck
from epd.errors import InputError
from epd.scene import scene_from_dict

BASE = {"name": "t", "particles": {"count": 20}, "domain": {"size_um": [20.0, 30.0]},
        "process": {"duration_s": 0.001}, "numerics": {"contact_softening": 1e-5, "state_bins": 2}}


def deck_of(effects, integrator="brownian", **over):
    raw = {**BASE, "effects": effects, "integrator": integrator}
    for k, v in over.items():
        raw[k] = {**raw.get(k, {}), **v} if isinstance(v, dict) else v
    return build_deck(scene_from_dict(raw))


def styles(text):
    pair, fixes = set(), set()
    for line in text.splitlines():
        t = line.split("#")[0].split()
        if not t:
            continue
        if t[0] == "if" and "then" in t:  # a guarded command (the callback fix): its then-branch
            t = [w.strip('"') for w in t[t.index("then") + 1:]]
        if t[0] == "pair_style":
            pair |= {w for w in t[1:] if w in ("table", "granular", "gran/hertz/history", "zero", "lj/cut")}
        if t[0] == "fix" and t[1] != "epd_charge":  # every deck's charge (atom_style sphere): checked below
            fixes.add(t[3])
    return pair, fixes


def base_fixes(integrator, extra=()):
    return {"brownian" if integrator == "brownian" else "nve/sphere", "wall/reflect", "enforce2d", "balance", *extra}


CASES = [
    (["van_der_waals"], "brownian", {"table"}, set()),
    (["double_layer"], "brownian", {"table"}, set()),
    (["contact"], "brownian", {"gran/hertz/history"}, set()),
    (["contact"], "dem", {"granular"}, set()),
    (["drag"], "brownian", set(), set()),
    (["drag", "brownian"], "brownian", set(), set()),
    (["drag", "drift"], "brownian", set(), {"efield"}),
    (["double_layer", "electrolysis"], "brownian", {"table"}, {"property/atom", "external"}),
    (["gravity"], "brownian", set(), {"addforce"}),
    (["electrode"], "brownian", set(), set()),
    (["contact", "electrode"], "brownian", {"gran/hertz/history"}, {"wall/gran"}),
    (["drag"], "dem", set(), {"viscous"}),
    (["drag", "brownian"], "dem", set(), {"langevin"}),
    (["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift", "electrolysis", "gravity",
      "electrode"], "brownian", {"table", "gran/hertz/history"},
     {"efield", "property/atom", "external", "addforce", "wall/gran"}),
]


@pytest.mark.parametrize(("effects", "integ", "pair", "fix"), CASES, ids=["+".join(c[0]) + "-" + c[1] for c in CASES])
def test_deck_has_exactly_the_styles_of_its_effects(effects, integ, pair, fix):
    deck = deck_of(effects, integ)
    p, f = styles(deck.text())
    assert p == pair
    assert f == base_fixes(integ, fix)
    charge = [ln for ln in deck.text().splitlines() if ln.startswith("fix epd_charge ")]
    assert charge == ["fix epd_charge all property/atom q ghost yes"]
    assert ("fix epd_callback" in deck.text()) == ("electrolysis" in effects)
    assert (deck.callback is not None) == ("electrolysis" in effects)
    if integ == "brownian":
        rng = re.findall(r"brownian \S+ \S+ rng (\w+)", deck.text())
        assert rng and set(rng) == {"gaussian" if "brownian" in effects else "none"}
    if "electrode" in effects:
        assert "wall/reflect ylo EDGE" in deck.text() and "yhi EDGE ylo" not in deck.text()


def test_layout_header_variables_sections():
    deck = deck_of(["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift", "electrolysis",
                    "electrode"])
    t = deck.text()
    assert t.startswith("# LAMMPS deck for scene 't'")
    assert "CONTACT SOFTENING" in t and "sha256" in t
    order = [t.index(f"# {s}") for s in ("variables", "settings", "particles", "force model", "fixes", "output",
                                         "run")]
    assert order == sorted(order)
    # every number of the command lines is a variable (integers and 0.0 of fixed syntax aside)
    body = t[t.index("# settings"):]
    for line in body.splitlines():
        code = line.split("#")[0]
        if code.strip() and not code.startswith("variable"):
            floats = re.findall(r"(?<![\w.$])-?\d+\.\d*[eE]?-?\d*(?![\w.])", code)
            assert set(floats) <= {"0.0"}, line
    assert "pair_coeff type_i type_j" in t  # argument order commented
    assert deck.setup.count("run ") == 0 and t.rstrip().endswith("run ${n_steps}")
    assert "dump epd_dump all custom" in t and "d_pH d_zeta_V d_kappa_per_m" in t
    r = deck.resume_setup("restart/restart.1000.bin")
    assert "read_restart restart/restart.1000.bin" in r and "read_data" not in r and "append yes" in r
    assert "\nset group" not in r and "\nunits micro" not in r and "\ngroup size_1" not in r
    assert "fix epd_state all property/atom" in r and "pair_coeff" in r


@pytest.mark.parametrize(("dim", "grid", "shift"), [(2, "* 1 1", "x"), (3, "* 1 *", "xz")])
def test_decomposition_cuts_across_the_field_and_balances_on_resume_too(dim, grid, shift):
    """No cut along y (the drift direction): the grid comes before the box, fresh and resumed, and the balance too."""
    over = {"domain": {"dimension": 3, "size_um": [10.0, 30.0, 10.0]}} if dim == 3 else {}
    deck = deck_of(["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift"], **over)
    fresh, resumed = deck.setup, deck.resume_setup("restart/restart.1000.bin")
    for text, box in ((fresh, "read_data"), (resumed, "read_restart")):
        assert text.count(f"\nprocessors {grid}\n") == 1 and text.index("\nprocessors ") < text.index(f"\n{box} ")
        assert re.search(rf"^fix epd_balance all balance \S+ \S+ shift {shift} \S+ \S+$", text, re.M), text
    assert f"# MPI decomposition: processors {grid}, cuts across the field only" in deck.text()


def test_ghost_charges_are_exchanged_only_when_a_pair_style_reads_them():
    from epd.deck.render import pair_reads_charge

    deck = deck_of(["van_der_waals", "double_layer", "contact", "drag", "drift", "electrolysis"])
    assert deck.callback is not None and not deck.callback.ghost_charge  # tables + granular: q only in fix efield
    assert not pair_reads_charge(deck.setup)
    assert pair_reads_charge("pair_style hybrid/overlay table linear 100 coul/debye 1.0 2.5\n")
    assert pair_reads_charge("pair_style lj/cut 2.5\nkspace_style pppm 1e-4\n")
    assert not pair_reads_charge("pair_style lj/cut 2.5  # not coul/long\nkspace_style none\n")


def test_dt_ten_times_over_limit_is_refused_with_limit_and_suggestion():
    d = deck_of(["van_der_waals", "double_layer", "contact", "drag", "brownian"])
    lim = d.dt_limit_s
    assert math.isfinite(lim) and d.dt_s <= lim
    with pytest.raises(InputError) as exc:
        deck_of(["van_der_waals", "double_layer", "contact", "drag", "brownian"], numerics={"dt_s": 10 * lim})
    msg = str(exc.value)
    assert msg.startswith("numerics.dt_s:") and f"{lim:.3g}" in msg and "try dt_s:" in msg


def test_dem_limits():
    d = deck_of(["contact", "drag"], "dem")
    contact = [k for k in d.dt_limits if k.startswith("inertial contact")]
    assert "inertial drag m/gamma" in d.dt_limits and len(contact) == 1 and contact[0].endswith("k_Hertz, with drag")
    m, g = d._model.classes[0].mass, d._model.classes[0].gamma
    assert d.dt_limits["inertial drag m/gamma"] == pytest.approx(m / g, rel=1e-12)
    assert d.dt_limits[contact[0]] < m / g  # the contact mode with drag is stricter than the drag alone


def test_overlapping_explicit_positions_are_refused():
    with pytest.raises(InputError, match=r"particles.positions_um\[1\].*overlap"):
        deck_of(["drag"], particles={"count": 2, "positions_um": [[5.0, 5.0], [5.5, 5.0]]})


def test_random_placement_has_no_overlaps_and_is_reproducible():
    d1 = deck_of(["drag"], particles={"count": 200}, domain={"suspension": {"fraction": 0.3}})
    d2 = deck_of(["drag"], particles={"count": 200}, domain={"suspension": {"fraction": 0.3}})
    assert d1.files["particles.data"] == d2.files["particles.data"]
    pos = d1._model.positions_um
    dx = pos[:, None, :] - pos[None, :, :]
    dx[..., 0] -= 20.0 * np.round(dx[..., 0] / 20.0)
    dist = np.sqrt((dx**2).sum(-1)) + np.eye(len(pos)) * 10
    assert dist.min() >= 0.84


def test_too_dense_placement_is_refused():
    with pytest.raises(InputError, match="domain.suspension.fraction"):
        deck_of(["drag"], particles={"count": 200}, domain={"suspension": {"fraction": 0.5}},
                numerics={"min_gap_nm": 100.0})


def _finite_tables(deck):
    for name, text in deck.files.items():
        if name.endswith(".table"):
            low = text.lower()
            assert "nan" not in low and "inf" not in low


def test_kappa_a_1000_builds_finite_tables():
    # no barrier: the vdW attraction at h_min (1.4e-8 N) presses contacts; 1e-5 softening sinks 9 % deep
    with pytest.raises(InputError, match=r"numerics.contact_softening: 1e-05 .*>= 0.0005.*table_inner_overlap"):
        deck_of(["van_der_waals", "double_layer", "contact", "drag"], suspension={"mg_mM": 175.0})
    d = deck_of(["van_der_waals", "double_layer", "contact", "drag"], suspension={"mg_mM": 175.0},
                numerics={"contact_softening": 5e-4})
    assert 3 * d._model.contact_overlap_frac <= 0.02
    ka = d._model.bulk_kappa * d._model.classes[0].radius_m
    assert 900 < ka < 1100
    _finite_tables(d)
    assert d.table_report["max_rel_force_error"] <= 1e-3


def test_the_bounds_a_refusal_suggests_pass():
    """The overlap refusal names a softening and a table_inner_overlap; either one, as printed, builds."""
    import re

    effects = ["van_der_waals", "double_layer", "contact", "drag"]
    asked = {"contact_softening": 5e-5, "table_inner_overlap": 0.05}
    with pytest.raises(InputError) as err:
        deck_of(effects, suspension={"mg_mM": 20.0}, numerics=asked)
    msg = str(err.value)
    softening = float(re.search(r"is not allowed; >= ([0-9.e+-]+):", msg).group(1))
    inner = float(re.search(r"raise table_inner_overlap to >= ([0-9.e+-]+)", msg).group(1))
    assert softening > asked["contact_softening"] and inner > asked["table_inner_overlap"], msg
    deck_of(effects, suspension={"mg_mM": 20.0}, numerics={**asked, "contact_softening": softening})
    deck_of(effects, suspension={"mg_mM": 20.0}, numerics={**asked, "table_inner_overlap": inner})
    # printed bounds round up (a Fig. 4b point needed 0.1008 and was told ">= 0.1", which it already had)
    from epd.effects.contact import _up
    assert [f"{_up(x):.2g}" for x in (0.1008, 2.02e-6, 0.1, 4.96e-4)] == ["0.11", "2.1e-06", "0.1", "0.0005"]


def test_no_electrolyte_at_all_builds_finite_tables():
    d = deck_of(["van_der_waals", "double_layer", "contact", "drag", "electrolysis"],
                suspension={"ph0": 7.0, "mg_mM": 0.0, "closure": "equilibrium"}, process={"current_density_mA_cm2": 0.0},
                numerics={"contact_softening": 6e-4})  # zeta -5 mV at pH 7: no barrier, contacts must hold vdW
    _finite_tables(d)
    assert len(d._model.bins) == 1  # j = 0: the pH cannot change
    # 1/kappa = 960 nm: the 1 um cap truncates the EDL where the omitted work is still 2.6 kT (> 0.05 kT): warned
    # with the energy lost and the cap that removes it
    assert any(w.startswith("PAIR TABLES TRUNCATED") for w in d.warnings) and "# WARNING: PAIR TABLES TRUNCATED" in d.text()
    assert d.table_report["truncated"] and 2.0 < d.table_report["omitted_kT"] < 3.0
    assert 3000 < d.table_report["cutoff_wanted_h_nm"] < 5000


def test_drift_without_current_needs_a_field():
    with pytest.raises(InputError, match="process.current_density_mA_cm2"):
        deck_of(["drag", "drift"], process={"current_density_mA_cm2": 0.0})
    d = deck_of([{"drift": {"field_V_m": 500.0}}, "drag"], process={"current_density_mA_cm2": 0.0})
    assert d._model.field_ref_V_m == 500.0


def test_electrolysis_handler_sets_state_from_ph_model():
    d = deck_of(["double_layer", "drag", "drift", "electrolysis"], suspension={"closure": "equilibrium"},
                process={"duration_s": 1.0, "current_density_mA_cm2": 0.4}, numerics={"state_bins": 8})
    h = d.callback.handlers[0]
    y = np.array([0.5e-6, 5e-6, 25e-6])
    typ, q, ph, zeta, kappa = h.state(y, 1.0, np.full(3, 420e-9))
    m = d._model
    assert ph[0] > ph[2] and typ[0] >= typ[2] >= 1 and typ.max() <= m.n_types
    for t, p in zip(typ, ph, strict=True):
        b = m.bins[(t - 1) // len(m.classes)]
        assert b.ph_lo - 1e-9 <= p <= b.ph_hi + 1e-9
    assert np.all(np.sign(q) == np.sign(zeta))


def test_the_deck_names_no_effect():
    """epd/deck/ sums what effects contribute: no effect name appears in it as a string."""
    from pathlib import Path

    from epd.effects import REGISTRY

    root = Path(__file__).resolve().parents[1] / "workflow" / "epd" / "deck"
    for p in root.glob("*.py"):
        text = p.read_text()
        for name in REGISTRY:
            assert f'"{name}"' not in text and f"'{name}'" not in text, (p.name, name)


def test_deck_variables_refuse_a_second_value():
    from epd.deck import DeckContext

    d = deck_of(["drag"])
    ctx = DeckContext(d._model)
    assert ctx.var("x", 1.0) == ctx.var("x", 1.0) == "${x}"
    with pytest.raises(ValueError, match="registered twice"):
        ctx.var("x", 2.0)


def test_an_overlap_refusal_offers_no_table_range_beyond_the_allowed_one():
    """At 1e-12 softening the held overlap is 745 % of the contact distance: deeper tables cannot help (their
    range ends at 0.5), so the refusal says to stiffen the contact, and its softening bound builds."""
    import re

    effects = ["van_der_waals", "double_layer", "contact", "drag"]
    with pytest.raises(InputError) as err:
        deck_of(effects, numerics={"contact_softening": 1e-12})
    msg = str(err.value)
    assert "raise table_inner_overlap" not in msg and "above its maximum 0.5" in msg, msg
    softening = float(re.search(r"is not allowed; >= ([0-9.e+-]+):", msg).group(1))
    deck_of(effects, numerics={"contact_softening": softening})

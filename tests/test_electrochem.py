"""Tests of epd.physics.electrochem (paper Eqs. 9-13), the `epd ph` command and its plot."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import erfc

from epd.cli import main
from epd.constants import D_CL, D_H, D_OH, E_CHARGE, EPS0, FARADAY, K_B, KW_MOL2_PER_M6, N_A
from epd.errors import InputError
from epd.physics import electrochem as ec
from epd.physics.electrochem import CathodeConditions, local_state

J_PAPER = 2.0  # A/m^2 = 0.2 mA/cm^2
KW = KW_MOL2_PER_M6


def cond(ph0=4.0, mg=0.0, j=J_PAPER, closure="equilibrium", profile="linear", **kw):
    return CathodeConditions(ph0=ph0, mg_mol_m3=mg, current_density_A_m2=j, closure=closure, profile=profile, **kw)


# ------------------------------------------------------------------ Eqs. 11-12
def test_nernst_layer_matches_eq12_both_forms():
    t = np.array([1e-3, 0.1, 0.5, 2.0, 30.0, 1000.0])
    for D in (D_H, D_OH):
        dn = ec.nernst_layer_thickness_m(t, D)
        from_excess = FARADAY * D * ec.surface_excess_mol_m3(J_PAPER, t, D) / J_PAPER
        np.testing.assert_allclose(dn, 2.0 * np.sqrt(D * t / math.pi), rtol=1e-12, atol=0)
        np.testing.assert_allclose(dn, from_excess, rtol=1e-12, atol=0)


def test_paper_numbers_after_2s():
    assert ec.nernst_layer_thickness_m(2.0) == pytest.approx(154e-6, rel=0.01)
    assert ec.surface_excess_mol_m3(J_PAPER, 2.0) == pytest.approx(0.34, rel=0.02)
    # m = n = 2 cancel: Eq. 11 written with 2 m j/(n F sqrt(pi D))
    m, n = 2, 2
    expected = 2 * m * J_PAPER * math.sqrt(2.0) / (n * FARADAY * math.sqrt(math.pi * D_H))
    assert ec.surface_excess_mol_m3(J_PAPER, 2.0) == pytest.approx(expected, rel=1e-14)


# ------------------------------------------------------------------ profiles
def test_ierfc_values_and_tail():
    assert ec.ierfc(0.0) == pytest.approx(1.0 / math.sqrt(math.pi), rel=1e-15)
    for z in (0.3, 1.0, 2.5, 5.0):
        integral, _ = quad(lambda s: erfc(s), z, np.inf, epsabs=0, epsrel=1e-12)
        assert ec.ierfc(z) == pytest.approx(integral, rel=1e-8)
    # large-z asymptote exp(-z^2)/(2 sqrt(pi) z^2) (1 - 3/(2 z^2)), no cancellation blow-up
    z = 12.0
    asym = math.exp(-z * z) / (2 * math.sqrt(math.pi) * z * z) * (1 - 3 / (2 * z * z) + 15 / (4 * z**4))
    assert ec.ierfc(z) == pytest.approx(asym, rel=1e-4)
    with np.errstate(all="raise", under="ignore"):
        tail = ec.ierfc(np.array([26.5, 40.0, 1e6, 1e300, np.inf]))
    assert np.all(tail == 0.0)


@pytest.mark.parametrize("t", [0.1, 2.0, 100.0])
def test_exact_profile_holds_all_produced_oh(t):
    produced = J_PAPER * t / FARADAY
    dn = ec.nernst_layer_thickness_m(t)
    exact, _ = quad(lambda x: ec.base_excess_exact(x, t, J_PAPER), 0, 40 * dn, points=[dn, 3 * dn], epsrel=1e-12, limit=200)
    linear, _ = quad(lambda x: ec.base_excess_linear(x, t, J_PAPER), 0, dn, epsrel=1e-12)
    assert exact == pytest.approx(produced, rel=1e-6)
    assert linear == pytest.approx(2.0 / math.pi * produced, rel=1e-6)
    assert ec.base_inventory_mol_m2(t, J_PAPER, profile="exact") == pytest.approx(exact, rel=1e-6)
    assert ec.base_inventory_mol_m2(t, J_PAPER, profile="linear") == pytest.approx(linear, rel=1e-6)


def test_surface_value_and_flux_of_both_profiles():
    t, D = 2.0, D_H
    d0 = ec.surface_excess_mol_m3(J_PAPER, t, D)
    dn = ec.nernst_layer_thickness_m(t, D)
    for f in (ec.base_excess_linear, ec.base_excess_exact):
        assert f(0.0, t, J_PAPER, D) == pytest.approx(d0, rel=1e-12)
    h = 1e-3 * dn
    flux_lin = -D * (ec.base_excess_linear(h, t, J_PAPER, D) - ec.base_excess_linear(0.0, t, J_PAPER, D)) / h
    assert flux_lin == pytest.approx(J_PAPER / FARADAY, rel=1e-9)
    # exact: second-order one-sided difference, O(h^2) ~ 1e-6
    y = [ec.base_excess_exact(k * h, t, J_PAPER, D) for k in range(3)]
    flux_ex = -D * (-3 * y[0] + 4 * y[1] - y[2]) / (2 * h)
    assert flux_ex == pytest.approx(J_PAPER / FARADAY, rel=1e-5)
    # linear profile: zero beyond delta_N
    assert ec.base_excess_linear(np.array([dn * 1.0000001, 2 * dn, 1e-2]), t, J_PAPER, D).max() == 0.0


def test_exact_profile_solves_fick_second_law():
    D, t = D_H, 2.0
    dn = ec.nernst_layer_thickness_m(t, D)
    x = np.linspace(0.05 * dn, 3.0 * dn, 60)
    ht, hx = 1e-4 * t, 1e-3 * dn
    dcdt = (ec.base_excess_exact(x, t + ht, J_PAPER, D) - ec.base_excess_exact(x, t - ht, J_PAPER, D)) / (2 * ht)
    c = [ec.base_excess_exact(x + k * hx, t, J_PAPER, D) for k in (-1, 0, 1)]
    d2cdx2 = (c[0] - 2 * c[1] + c[2]) / hx**2
    scale = np.max(np.abs(dcdt))
    assert np.max(np.abs(dcdt - D * d2cdx2)) / scale < 1e-5


def test_compare_profiles_reports_the_difference():
    cmp = ec.compare_profiles(2.0, J_PAPER)
    assert cmp.inventory_linear_mol_m2 / cmp.inventory_exact_mol_m2 == pytest.approx(2 / math.pi, rel=1e-12)
    assert cmp.inventory_ratio == pytest.approx(2 / math.pi, rel=1e-15)
    assert cmp.inventory_exact_mol_m2 == pytest.approx(J_PAPER * 2.0 / FARADAY, rel=1e-12)
    # the exact profile has a tail beyond delta_N: the largest gap is near delta_N, of order 0.3 Delta(0)
    assert cmp.x_of_max_difference_m == pytest.approx(cmp.nernst_layer_m, rel=0.02)
    expected_gap = float(ec.base_excess_exact(cmp.nernst_layer_m, 2.0, J_PAPER))
    assert cmp.max_abs_difference_mol_m3 == pytest.approx(expected_gap, rel=1e-3)
    zero = ec.compare_profiles(0.0, J_PAPER)
    assert zero.inventory_exact_mol_m2 == 0.0 and zero.max_abs_difference_mol_m3 == 0.0


def test_t_zero_and_j_zero_give_no_excess_without_warnings():
    x = np.linspace(0, 1e-2, 11)
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        for prof in ("linear", "exact"):
            assert np.all(ec.base_excess(x, 0.0, J_PAPER, profile=prof) == 0.0)
            assert np.all(ec.base_excess(x, 5.0, 0.0, profile=prof) == 0.0)
            st = local_state(cond(profile=prof), x, 0.0)
            np.testing.assert_allclose(st.pH, 4.0, rtol=1e-12)


# ------------------------------------------------------------------ closures
def test_pure_water_is_ph7():
    for prof in ("linear", "exact"):
        st = local_state(cond(ph0=7.0, mg=0.0, profile=prof), np.array([0.0, 1e-4, 1e-2]), 0.0)
        np.testing.assert_allclose(st.pH, 7.0, rtol=1e-9, atol=0)
        np.testing.assert_allclose(st.c_H * st.c_OH, KW, rtol=1e-9)


@pytest.mark.parametrize("closure", ["paper", "equilibrium"])
@pytest.mark.parametrize("profile", ["linear", "exact"])
def test_bulk_ph_far_from_cathode(closure, profile):
    for ph0, mg in [(4.0, 0.0), (4.3, 0.02), (2.5, 1.0), (9.0, 0.5)]:
        st = local_state(cond(ph0=ph0, mg=mg, closure=closure, profile=profile), 1e-2, np.array([0.5, 2.0, 10.0]))
        np.testing.assert_allclose(st.pH, ph0, rtol=1e-9, atol=0)


def test_equilibrium_iep_crossing_at_017s():
    c = cond(ph0=4.0, mg=0.0, closure="equilibrium")
    t = ec.ph_crossing_time_s(c, 6.3)
    assert t == pytest.approx(0.17, abs=0.02)
    assert float(ec.surface_ph(c, t)) == pytest.approx(6.3, abs=1e-9)
    # analytic inversion of the proton balance + Eq. 11
    ch = 10 ** (3 - 6.3)
    delta = (c.c_h0_mol_m3 - KW / c.c_h0_mol_m3) - (ch - KW / ch)
    t_analytic = (delta * FARADAY * math.sqrt(math.pi * D_H) / (2 * J_PAPER)) ** 2
    assert t == pytest.approx(t_analytic, rel=1e-9)
    # later at lower pH or lower current (physics.md)
    assert ec.ph_crossing_time_s(cond(ph0=3.5), 6.3) > t
    assert ec.ph_crossing_time_s(cond(j=1.0), 6.3) > t
    # edge cases: already above, never reached, no current
    assert ec.ph_crossing_time_s(c, 3.0) == 0.0
    assert ec.ph_crossing_time_s(cond(j=0.0), 6.3) is None


def test_surface_ph_at_2s_both_closures():
    eq = float(ec.surface_ph(cond(closure="equilibrium"), 2.0))
    pa = float(ec.surface_ph(cond(closure="paper"), 2.0))
    d = ec.surface_excess_mol_m3(J_PAPER, 2.0)
    p = 0.1 - KW / 0.1 - d
    assert eq == pytest.approx(3 - math.log10(KW / abs(p)), abs=1e-6)  # strongly basic: c_H ~ Kw/|P|
    assert eq == pytest.approx(10.385, abs=0.01)
    assert pa == pytest.approx(3 - math.log10(0.1 * 0.1 / (0.1 + d)), abs=1e-12)
    assert pa == pytest.approx(4.646, abs=0.01)


def test_paper_closure_stays_below_55_for_10s():
    c = cond(ph0=4.0, mg=0.0, closure="paper")
    t = np.linspace(0, 10.0, 201)
    ph = ec.surface_ph(c, t)
    assert np.all(np.diff(ph) > 0)
    assert ph[-1] < 5.5
    assert ph[-1] == pytest.approx(4.938, abs=0.005)  # what it really does at 10 s
    assert float(ec.surface_ph(c, 100.0)) == pytest.approx(5.402, abs=0.005)  # "near 5 for tens of seconds"
    assert ec.ph_crossing_time_s(c, 6.3) is None  # never reaches the IEP within 1000 s
    # pH 5: c_H = 0.01 = K/(c0 + Delta) -> Delta = 0.9 mol/m^3, inverted with Eq. 11
    t5 = 2.0 * (0.9 / ec.surface_excess_mol_m3(J_PAPER, 2.0)) ** 2
    assert ec.ph_crossing_time_s(c, 5.0) == pytest.approx(t5, rel=1e-9)
    assert t5 == pytest.approx(13.8, abs=0.1)


@pytest.mark.parametrize("closure", ["paper", "equilibrium"])
def test_charge_neutrality_everywhere(closure):
    x = np.linspace(0, 1e-3, 101)[:, None]
    t = np.array([0.0, 0.05, 0.17, 1.0, 10.0, 1000.0])
    for ph0, mg, j, prof in itertools.product([1.0, 4.0, 6.9, 10.0], [0.0, 0.02, 5.0], [0.5, 2.0, 100.0], ["linear", "exact"]):
        try:
            c = cond(ph0=ph0, mg=mg, j=j, closure=closure, profile=prof)
        except InputError:
            assert closure == "equilibrium" and ph0 > 7
            continue
        st = local_state(c, x, t)
        assert np.max(np.abs(st.charge_imbalance())) < 1e-9
        if closure == "equilibrium":
            np.testing.assert_allclose(st.c_H * st.c_OH, KW, rtol=1e-9)


def test_ph_range():
    c = cond(profile="exact")
    lo, hi = ec.ph_range(c, 2.0)
    assert lo == pytest.approx(4.0, abs=1e-12)
    assert hi == pytest.approx(float(ec.surface_ph(c, 2.0)), abs=1e-12)
    lo2, _ = ec.ph_range(c, 2.0, x_max_m=100e-6)
    assert lo2 == pytest.approx(float(local_state(c, 100e-6, 2.0).pH), abs=1e-12)
    assert lo < lo2 < hi
    assert ec.ph_range(c, 0.0) == pytest.approx((4.0, 4.0), abs=1e-12)


def test_broadcasting_shapes():
    c = cond(profile="exact")
    st = local_state(c, np.linspace(0, 1e-3, 7)[:, None], np.array([0.1, 1.0, 2.0]))
    for name in ("pH", "c_H", "c_OH", "c_Mg", "c_A", "c_counter", "kappa_per_m", "conductivity_S_m", "field_V_m"):
        assert getattr(st, name).shape == (7, 3), name
    particles = np.random.default_rng(1).uniform(0, 5e-4, 100_000)
    st = local_state(c, particles, 1.5)
    assert st.pH.shape == (100_000,) and np.all(np.isfinite(st.pH))


# ------------------------------------------------------------------ kappa, conductivity, field
def test_bulk_kappa_ph4():
    st = local_state(cond(ph0=4.0, mg=0.0), 0.0, 0.0)
    # independent Eq. 8: H+ 0.1, A- 0.1 - 1e-7, OH- 1e-7 mol/m^3 (all monovalent)
    s = 0.1 + (0.1 - 1e-7) + 1e-7
    kappa = math.sqrt(E_CHARGE**2 * N_A * s / (EPS0 * 78.0 * K_B * 298.0))
    assert float(st.kappa_per_m) == pytest.approx(kappa, rel=1e-12)
    assert 1 / float(st.kappa_per_m) == pytest.approx(30e-9, rel=0.02)
    # paper closure at pH 4: H+ 0.1 and OH- c0 = 0.1 -> same ionic strength
    assert float(local_state(cond(closure="paper"), 0.0, 0.0).kappa_per_m) == pytest.approx(kappa, rel=1e-6)


def test_conductivity_hcl_and_pure_water():
    # 1 mM HCl: limiting molar conductivities lambda(H+) 349.65, lambda(Cl-) 76.31 S cm^2/mol
    textbook = (349.65 + 76.31) * 1e-4 * 1.0  # S/m
    st = local_state(cond(ph0=3.0, mg=0.0, j=0.0), 0.0, 0.0)
    assert float(st.c_A) == pytest.approx(1.0, rel=1e-7)
    assert float(st.conductivity_S_m) == pytest.approx(textbook, rel=0.03)
    assert float(st.conductivity_S_m) == pytest.approx(0.0426, rel=0.01)
    direct = ec.conductivity_S_m([1.0, 1.0], [1, -1], [D_H, D_CL])
    assert float(direct) == pytest.approx(textbook, rel=0.03)
    # pure water: 5.5e-6 S/m (lambda H+ + lambda OH- = 349.65 + 198 S cm^2/mol at 1e-4 mol/m^3)
    pw = local_state(cond(ph0=7.0, j=0.0), 0.0, 0.0)
    assert float(pw.conductivity_S_m) == pytest.approx((349.65 + 198.0) * 1e-4 * 1e-4, rel=0.03)


def test_field_is_j_over_sigma():
    c = cond(ph0=4.3, mg=0.02, profile="exact")
    st = local_state(c, np.linspace(0, 3e-4, 31), 2.0)
    np.testing.assert_allclose(st.field_V_m * st.conductivity_S_m, J_PAPER, rtol=1e-12)
    assert np.all(local_state(cond(j=0.0), 0.0, 1.0).field_V_m == 0.0)


# ------------------------------------------------------------------ robustness sweep (item 7)
def test_no_overflow_nan_or_warning_sweep():
    x = np.concatenate([[0.0], np.geomspace(1e-9, 1e-2, 40)])[:, None]
    t = np.array([0.0, 1e-9, 1e-3, 0.17, 2.0, 60.0, 1000.0])
    count = 0
    with warnings.catch_warnings(), np.errstate(over="raise", divide="raise", invalid="raise"):
        warnings.simplefilter("error")
        for ph0, mg, j, closure, prof in itertools.product(
            [1e-3, 0.5, 3.0, 4.0, 7.0, 10.0, 13.999],
            [0.0, 1e-6, 0.02, 1.0, 10.0],
            [0.0, 1e-6, 2.0, 100.0],
            ec.CLOSURES,
            ec.PROFILES,
        ):
            try:
                c = cond(ph0=ph0, mg=mg, j=j, closure=closure, profile=prof)
            except InputError:
                c_h0 = 10 ** (3 - ph0)
                assert closure == "equilibrium" and c_h0 + 2 * mg - KW / c_h0 < 0
                continue
            st = local_state(c, x, t)
            for name in ("pH", "c_H", "c_OH", "c_counter", "kappa_per_m", "conductivity_S_m", "field_V_m"):
                a = getattr(st, name)
                assert np.all(np.isfinite(a)), (name, c)
            assert np.all(st.c_H > 0) and np.all(st.c_OH > 0) and np.all(st.c_A >= 0) and np.all(st.c_counter >= 0)
            assert np.all(st.pH > -0.1)
            if closure == "equilibrium":  # the paper's K << Kw for basic pH0: its pH may exceed 14
                assert np.all(st.pH < 14.1)
            lo, hi = ec.ph_range(c, 1000.0, 1e-2)
            assert math.isfinite(lo) and math.isfinite(hi) and lo <= hi
            count += 1
    assert count > 250


# ------------------------------------------------------------------ input errors
@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"ph0": 15.0}, "ph0"),
        ({"ph0": 0.0}, "ph0"),
        ({"ph0": 14.0}, "ph0"),
        ({"ph0": float("nan")}, "ph0"),
        ({"mg": -0.1}, "mg_mol_m3"),
        ({"j": -1.0}, "current_density_A_m2"),
        ({"j": float("inf")}, "current_density_A_m2"),
        ({"closure": "nernst"}, "closure"),
        ({"profile": "cubic"}, "profile"),
        ({"temperature_K": 0.0}, "temperature_K"),
        ({"D_profile": -1e-9}, "D_profile"),
    ],
)
def test_input_errors(kwargs, field):
    with pytest.raises(InputError) as ei:
        cond(**kwargs)
    assert ei.value.field == field
    assert field in str(ei.value)


def test_equilibrium_closure_rejects_unreachable_ph0():
    with pytest.raises(InputError) as ei:
        cond(ph0=8.0, mg=0.0, closure="equilibrium")
    msg = str(ei.value)
    assert "ph0" in msg and "mg_mM" in msg and "<= 7" in msg
    cond(ph0=8.0, mg=0.0, closure="paper")  # the paper closure has no such constraint
    mg_min = 0.5 * (KW / 1e-5 - 1e-5)
    cond(ph0=8.0, mg=1.001 * mg_min, closure="equilibrium")
    with pytest.raises(InputError):
        cond(ph0=8.0, mg=0.999 * mg_min, closure="equilibrium")


def test_negative_or_nan_coordinates_rejected():
    c = cond()
    with pytest.raises(InputError, match="x_m"):
        local_state(c, np.array([1e-6, -1e-9]), 1.0)
    with pytest.raises(InputError, match="t_s"):
        local_state(c, 0.0, -1.0)
    with pytest.raises(InputError, match="x_m"):
        local_state(c, np.nan, 1.0)


# ------------------------------------------------------------------ CLI
BASE_ARGS = ["ph", "--ph0", "4", "--current-density-mA-cm2", "0.2", "--mg-mM", "0", "--time-s", "0.5"]


def test_cli_json_in_process(capsys):
    rc = main(BASE_ARGS + ["--closure", "equilibrium", "--profile", "exact", "--points", "51", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("x_um", "pH", "surface_pH", "nernst_layer_um", "debye_length_nm", "field_V_m", "surface_pH_crossing_time_s"):
        assert key in out
    assert len(out["x_um"]) == len(out["pH"]) == 51
    c = cond(closure="equilibrium", profile="exact")
    assert out["surface_pH"] == pytest.approx(float(ec.surface_ph(c, 0.5)), abs=1e-12)
    assert out["pH"][0] == pytest.approx(out["surface_pH"], abs=1e-12)
    assert out["nernst_layer_um"] == pytest.approx(1e6 * float(ec.nernst_layer_thickness_m(0.5)), rel=1e-12)
    assert out["surface_pH_crossing_time_s"] == pytest.approx(0.1685, abs=0.001)
    assert out["pH"][-1] == pytest.approx(4.0, abs=0.01)  # 3 Nernst layers out: nearly bulk


def test_cli_text_output(capsys):
    assert main(BASE_ARGS + ["--closure", "paper"]) == 0
    text = capsys.readouterr().out
    assert "surface pH" in text and "Nernst layer" in text


@pytest.mark.parametrize(
    "extra, option, value",
    [
        (["--ph0", "15"], "--ph0", "15"),
        (["--current-density-mA-cm2", "-1"], "--current-density-mA-cm2", "-1"),
        (["--mg-mM", "-0.5"], "--mg-mM", "-0.5"),
        (["--points", "1"], "--points", "1"),
        (["--ph0", "8", "--closure", "equilibrium"], "--ph0", "8"),
        (["--plot", "fig.jpg"], "--plot", "fig.jpg"),
    ],
)
def test_cli_bad_options(capsys, extra, option, value):
    rc = main(BASE_ARGS + extra)
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert option in err and value in err and "allowed" in err


def test_cli_console_script_json(tmp_path):
    exe = Path(sys.executable).with_name("epd")
    args = [str(exe)] + BASE_ARGS + ["--closure", "equilibrium", "--json"]
    res = subprocess.run(args, capture_output=True, text=True, timeout=60, check=False)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["surface_pH"] == pytest.approx(9.8538, abs=1e-3)
    assert out["nernst_layer_um"] == pytest.approx(77.0, rel=0.01)
    assert len(out["x_um"]) == 201
    bad = subprocess.run([str(exe), "ph", "--ph0", "15"], capture_output=True, text=True, timeout=60, check=False)
    assert bad.returncode == 2 and "--ph0" in bad.stderr and "15" in bad.stderr


def test_cli_plot_png_and_pdf(tmp_path, capsys):
    from PIL import Image

    png = tmp_path / "fig2.png"
    rc = main(["ph", "--ph0", "4.3", "--mg-mM", "0.02", "--current-density-mA-cm2", "0.2", "--time-s", "3", "--plot", str(png), "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plot"] == str(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert 10_000 < png.stat().st_size < 2_000_000
    with Image.open(png) as im:
        assert 400 < im.width < 2000 and 300 < im.height < 1500
    pdf = tmp_path / "fig2.pdf"
    assert main(["ph", "--closure", "equilibrium", "--profile", "exact", "--plot", str(pdf)]) == 0
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 5_000

"""The coagulation time predicted from the chemistry (epd.physics.coagulation_time, epd.predicted_tc)."""

import math

import numpy as np
import pytest

from epd.constants import D_H, FARADAY, K_B, TEMPERATURE
from epd.errors import InputError
from epd.physics.coagulation_time import barrier_kT, predicted_coagulation_time_s, zone_history
from epd.physics.electrochem import CathodeConditions, ph_crossing_time_s
from epd.physics.zeta import ZetaCurve

KT = K_B * TEMPERATURE
H0 = 10e-9


def bump_energy(h, zeta_V, kappa_per_m):
    """A pair energy whose barrier is zeta in mV, in kT: kT (zeta / 1 mV) (h/h0) exp(1 - h/h0), peak 1 at h0."""
    return KT * (zeta_V / 1e-3) * (h / H0) * np.exp(1.0 - h / H0) + 0.0 * kappa_per_m


LINEAR_ZETA = ZetaCurve(np.array([4.0, 8.0]), np.array([0.040, -0.040]))  # 40 - 20 (pH - 4) mV


def test_barrier_of_the_bump_is_its_zeta_in_mV_and_none_when_it_attracts():
    b = barrier_kT(bump_energy, np.array([0.035, 0.010, -0.010]), 1e8, KT, 2e-9)
    assert b[0] == pytest.approx(35.0, rel=1e-4) and b[1] == pytest.approx(10.0, rel=1e-4)
    assert b[2] == -np.inf  # all attractive: the largest energy is at the far end


def test_hand_computed_case_paper_closure_linear_profile():
    """pH0 4, no Mg, paper closure: pH = 4 + log10(1 + Delta/c0), c0 = 0.1 mol/m^3. zeta = 10 mV (barrier 10 kT)
    at pH 5.5, i.e. Delta* = 0.1 (10^1.5 - 1) = 3.0623 mol/m^3. Linear profile: Delta = 2 j sqrt(t)/(F sqrt(pi D))
    - j x/(F D), so sqrt(t_c) = (Delta* + j x/(F D)) F sqrt(pi D) / (2 j); j = 10 A/m^2: 6.383 s at x = 0."""
    cond = CathodeConditions(ph0=4.0, current_density_A_m2=10.0)
    x = np.array([0.0, 20e-6])
    d_star = 0.1 * (10**1.5 - 1.0)
    hand = ((d_star + 10.0 * x / (FARADAY * D_H)) * FARADAY * math.sqrt(math.pi * D_H) / 20.0) ** 2
    assert hand[0] == pytest.approx(6.383, abs=1e-3)
    tc = predicted_coagulation_time_s(cond, LINEAR_ZETA, x, 60.0, bump_energy, h_min_m=2e-9)
    assert tc.shape == (2,)
    np.testing.assert_allclose(tc, hand, rtol=1e-5)
    # beyond the horizon: inf; a scalar x gives a 0-d array
    assert predicted_coagulation_time_s(cond, LINEAR_ZETA, 0.0, 6.0, bump_energy, h_min_m=2e-9) == np.inf


def test_no_barrier_at_the_bulk_state_is_t_c_zero():
    cond = CathodeConditions(ph0=7.0, current_density_A_m2=10.0)  # zeta = -20 mV: the bump attracts
    assert predicted_coagulation_time_s(cond, LINEAR_ZETA, 0.0, 60.0, bump_energy, h_min_m=2e-9) == 0.0


def test_real_dlvo_regimes_of_the_paper():
    """Paper DLVO of ZrO2 (h_min 2 nm): 8 mM Mg(OH)2 has no barrier from the start; pH 4 without electrolyte
    at 0.2 mA/cm^2 keeps it past 60 s under the paper's closure; the current densities of Fig. 4c fall in the
    paper's t_c classes (0.4: < 30 s, 0.8: < 10 s, 0.2: > 30 s) and t_c falls with j."""
    z = ZetaCurve.default()

    def tc(ph0, mg, j, closure="paper", x=5e-6):
        c = CathodeConditions.from_lab_units(ph0, mg, j, closure=closure)
        return float(predicted_coagulation_time_s(c, z, x, 60.0, h_min_m=2e-9))

    assert tc(4.0, 8.0, 0.2) == 0.0
    assert tc(4.0, 0.0, 0.2) == math.inf
    fig4c = [tc(4.0, 0.0, j) for j in (0.4, 0.8, 1.3, 1.6)]
    assert 10.0 < fig4c[0] < 30.0 and fig4c[1] < 10.0
    assert all(a > b for a, b in zip(fig4c, fig4c[1:], strict=False))


def test_equilibrium_closure_sweeps_through_the_iep_and_is_caught():
    """The equilibrium closure passes from pH ~5 to ~9 within milliseconds: the barrier is below 10 kT only
    briefly, between two grid times; t_c lies before the surface reaches the IEP (zeta = 0 leaves no barrier)."""
    z = ZetaCurve.default()
    c = CathodeConditions.from_lab_units(4.0, 0.0, 1.0, closure="equilibrium")
    tc = float(predicted_coagulation_time_s(c, z, 0.0, 60.0, h_min_m=2e-9))
    t_iep = ph_crossing_time_s(c, z.iep_pH)
    t_55 = ph_crossing_time_s(c, 5.5)
    assert t_55 < tc <= t_iep * (1 + 1e-5)
    hist = zone_history(c, z, [0.0, tc * 0.999, 1.0], 0.0, h_min_m=2e-9)
    assert hist.barrier_kT[0, 1] >= 10.0 and hist.barrier_kT[0, 2] > 10.0  # the barrier is back at 1 s


def test_bad_horizon_and_negative_distance_are_refused():
    c = CathodeConditions(ph0=4.0)
    with pytest.raises(InputError, match="horizon_s"):
        predicted_coagulation_time_s(c, LINEAR_ZETA, 0.0, 0.0, bump_energy)
    with pytest.raises(InputError, match="x_m"):
        predicted_coagulation_time_s(c, LINEAR_ZETA, -1e-6, 10.0, bump_energy)


def test_scene_prediction_uses_the_scenes_felt_potential_and_zone():
    """epd.predicted_tc on the shipped stable paper scene: its zone's median height, the felt potential of its
    effects, and t_c close to the plain DLVO prediction at that height (the cutoff shifts the energy by <= 0.05 kT)."""
    from epd.predicted_tc import predict_tc, zone_distance_m
    from epd.scene import load_scene

    scene = load_scene("paper_stable")
    d = scene.to_dict()
    d["process"]["current_density_mA_cm2"] = 0.8
    from epd.scene import scene_from_dict

    scene = scene_from_dict(d)
    p = predict_tc(scene)
    assert p.x_zone_m == pytest.approx(zone_distance_m(d)) and 1e-6 < p.x_zone_m < 30e-6
    c = CathodeConditions.from_lab_units(d["suspension"]["ph0"], d["suspension"]["mg_mM"], 0.8,
                                         closure=d["suspension"]["closure"])
    plain = float(predicted_coagulation_time_s(c, ZetaCurve.default(), p.x_zone_m, 60.0,
                                               h_min_m=d["numerics"]["h_min_nm"] * 1e-9))
    assert p.t_c_s == pytest.approx(plain, rel=0.02) and p.reached
    assert "cut at" in p.potential

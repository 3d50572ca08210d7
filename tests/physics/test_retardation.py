"""Retarded van der Waals (Gregory 1981) against its formula, its derivative and its limits."""

import mpmath as mp
import numpy as np
import pytest

from epd.constants import ZRO2_HAMAKER
from epd.physics import dlvo
from epd.physics.retardation import (
    GREGORY_B,
    retarded_vdw_energy,
    retarded_vdw_energy_sphere_plate,
    retarded_vdw_force,
    retarded_vdw_force_sphere_plate,
)

A = 420e-9
LAM = 100e-9


def _gregory(h, r_eff, lam=LAM, hamaker=ZRO2_HAMAKER):
    """Gregory 1981 in 50-digit arithmetic: V = -(H R/(6h)) [1 - (b h/lam) ln(1 + lam/(b h))]."""
    mp.mp.dps = 50
    h = mp.mpf(h)
    return -(hamaker * r_eff / (6 * h)) * (1 - (GREGORY_B * h / lam) * mp.log(1 + lam / (GREGORY_B * h)))


@pytest.mark.parametrize("h", [0.5e-9, 2e-9, 10e-9, 60e-9, 300e-9, 2e-6])
def test_energy_and_force_are_gregorys_formula(h):
    r_eff = A * 300e-9 / (A + 300e-9)
    assert retarded_vdw_energy(h, A, 300e-9) == pytest.approx(float(_gregory(h, r_eff)), rel=1e-10)
    mp.mp.dps = 50
    f_ref = -mp.diff(lambda x: _gregory(x, r_eff), mp.mpf(h))
    assert retarded_vdw_force(h, A, 300e-9) == pytest.approx(float(f_ref), rel=1e-8)
    assert retarded_vdw_energy_sphere_plate(h, A) == pytest.approx(float(_gregory(h, A)), rel=1e-10)
    f_ref_p = -mp.diff(lambda x: _gregory(x, A), mp.mpf(h))
    assert retarded_vdw_force_sphere_plate(h, A) == pytest.approx(float(f_ref_p), rel=1e-8)


def test_limits_and_hold():
    # near contact: Hamaker's -H a/(12 h) (equal spheres), the retarded energy is never deeper
    h = np.geomspace(0.4e-9, 1e-6, 200)
    ret, ham = retarded_vdw_energy(h, A, A), -ZRO2_HAMAKER * A / (12 * h)
    assert np.all(ret >= ham)
    h0 = 1e-12  # g -> 1 only slowly (1 - x ln(1/x)): 0.92 at 0.4 nm, 0.9995 at 1 pm
    assert retarded_vdw_energy(h0, A, A, h_min=h0) / (-ZRO2_HAMAKER * A / (12 * h0)) == pytest.approx(1.0, abs=1e-3)
    assert np.all(np.diff(ret) > 0)  # monotone attraction
    # far: -H R lam/(12 b h^2) (the 1/h^2 tail)
    far = 50e-6
    assert retarded_vdw_energy(far, A, A) == pytest.approx(-ZRO2_HAMAKER * (A / 2) * LAM / (12 * GREGORY_B * far**2),
                                                           rel=2e-3)
    # below h_min the force is held and the energy continued linearly (F = -dV/dh still holds)
    hm = 2e-9
    assert retarded_vdw_force(1e-9, A, A, h_min=hm) == retarded_vdw_force(hm, A, A, h_min=hm)
    e1, e0 = retarded_vdw_energy(1e-9, A, A, h_min=hm), retarded_vdw_energy(hm, A, A, h_min=hm)
    assert e1 - e0 == pytest.approx(retarded_vdw_force(hm, A, A, h_min=hm) * 1e-9, rel=1e-12)
    # it attracts less than Hamaker's sphere-sphere Eq. 5 at every gap beyond a few nm
    h2 = np.geomspace(5e-9, 400e-9, 50)
    assert np.all(retarded_vdw_energy(h2, A, A) > dlvo.vdw_energy(h2, A, A))

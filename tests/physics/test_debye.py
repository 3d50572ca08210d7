import numpy as np
import pytest

from epd.physics.debye import debye_kappa, debye_length, ionic_strength_mol_m3, kappa_from_ionic_strength


def test_debye_length_of_1mM_1to1_salt_is_9p6nm():
    lam = debye_length(debye_kappa([1.0, 1.0], [1, -1]))
    assert lam == pytest.approx(9.6e-9, rel=0.01)


def test_valence_weighting_and_ionic_strength_form_agree():
    # 1 mM MgCl2: I = 0.5 (1*4 + 2*1) = 3 mM
    c, z = [1.0, 2.0], [2, -1]
    assert ionic_strength_mol_m3(c, z) == pytest.approx(3.0)
    assert debye_kappa(c, z) == pytest.approx(kappa_from_ionic_strength(3.0), rel=1e-12)


def test_paper_debye_range_ends():
    # 38 nm and 2.7 nm correspond to about 0.064 mM and 12.7 mM of 1:1 salt at 298 K
    for lam_nm in (38.0, 2.7):
        i = (9.6 / lam_nm) ** 2  # mM, since 1/kappa ~ 1/sqrt(I)
        assert debye_length(kappa_from_ionic_strength(i)) * 1e9 == pytest.approx(lam_nm, rel=0.01)


def test_vectorised_and_zero_concentration_gives_zero_kappa():
    k = debye_kappa([np.array([0.0, 1.0, 4.0]), np.array([0.0, 1.0, 4.0])], [1, -1])
    assert k[0] == 0.0
    assert k[2] / k[1] == pytest.approx(2.0)

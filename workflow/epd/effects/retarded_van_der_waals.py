"""Retarded van der Waals attraction between particles (Gregory 1981), an alternative to van_der_waals."""

from __future__ import annotations

from ..fields import F
from ..pair_potential import Term
from ..physics import retardation as R
from .base import Effect


class RetardedVanDerWaals(Effect):
    """Hamaker attraction damped by retardation, Gregory 1981 (J. Colloid Interface Sci. 83:138).

    V(h) = -(H R/(6 h)) [1 - (b h/lambda) ln(1 + lambda/(b h))], R = a1 a2/(a1 + a2), b = 5.32, lambda =
    ``wavelength_nm`` (J; h = r - a1 - a2 in m, H = particles.hamaker_J); sphere-plate with R = a for the
    cathode. Force held below h_min (numerics.h_min_nm) like the Hamaker form. Summed into the same pair
    tables as the other pair terms (epd.pair_potential); the alternative to van_der_waals, not an addition.
    """

    name = "retarded_van_der_waals"
    order = 11
    excludes = ("van_der_waals",)
    parameters = {
        "wavelength_nm": F("float", 100.0, "characteristic wavelength of the retardation (Gregory 1981: ~100 nm)",
                           "nm", 1.0, 1e4),
    }

    def pair_terms(self, s1, s2, medium) -> tuple[Term, ...]:
        a1, a2, H, hmin = s1.radius_m, s2.radius_m, medium.hamaker_J, medium.h_min_m
        lam = self.params["wavelength_nm"] * 1e-9
        return (Term(self.name, lambda h: R.retarded_vdw_energy(h, a1, a2, H, lam, hmin),
                     lambda h: R.retarded_vdw_force(h, a1, a2, H, lam, hmin)),)

    def wall_terms(self, s, wall, medium) -> tuple[Term, ...]:
        a, H, hmin = s.radius_m, wall.hamaker_J, medium.h_min_m
        lam = self.params["wavelength_nm"] * 1e-9
        return (Term(self.name, lambda h: R.retarded_vdw_energy_sphere_plate(h, a, H, lam, hmin),
                     lambda h: R.retarded_vdw_force_sphere_plate(h, a, H, lam, hmin)),)

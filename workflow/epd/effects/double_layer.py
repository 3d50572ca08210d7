"""Screened electrostatic (electric double layer) repulsion (paper Eqs. 6-8), tabulated per state pair."""

from __future__ import annotations

from ..pair_potential import Term
from ..physics import dlvo
from .base import Effect


class DoubleLayer(Effect):
    """Screened electrostatics, paper Eqs. 6-7 in SI, per pair of particle states.

    V(h) = 4 pi eps0 eps_r a_i a_j psi_i psi_j exp(-kappa h)/(h + a_i + a_j) (J), psi = zeta(pH) (V),
    kappa from the ion inventory (Eq. 8; 1/m). Each atom type is a (state bin, size class): the state bin
    fixes (pH, zeta, kappa); a pair of different bins uses kappa = (kappa_i + kappa_j)/2 (the mean
    screening of the two environments) and psi_i psi_j. Force held below h_min, like the vdW force.
    Tables end where the omitted work drops below numerics.cutoff_tolerance_kT (capped by numerics.max_cutoff_nm).
    """

    name = "double_layer"
    order = 20

    def pair_terms(self, s1, s2, medium) -> tuple[Term, ...]:
        a1, a2, eps, hmin = s1.radius_m, s2.radius_m, medium.eps_r, medium.h_min_m
        p1, p2 = s1.zeta_V, s2.zeta_V
        kap = 0.5 * (s1.kappa_per_m + s2.kappa_per_m)  # mixed pair: the mean screening of the two states
        return (Term(self.name, lambda h: dlvo.edl_energy(h, a1, a2, p1, p2, kap, eps, h_hold=hmin),
                     lambda h: dlvo.edl_force(h, a1, a2, p1, p2, kap, eps, h_hold=hmin)),)

    def wall_terms(self, s, wall, medium) -> tuple[Term, ...]:
        a, p, pw, kap, eps, hmin = s.radius_m, s.zeta_V, wall.zeta_V, s.kappa_per_m, medium.eps_r, medium.h_min_m
        return (Term(self.name, lambda h: dlvo.edl_energy_sphere_plate(h, a, p, pw, kap, eps, h_hold=hmin),
                     lambda h: dlvo.edl_force_sphere_plate(h, a, p, pw, kap, eps, h_hold=hmin)),)

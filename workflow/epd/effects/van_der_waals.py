"""van der Waals attraction between particles (paper Eq. 5), tabulated."""

from __future__ import annotations

from ..pair_potential import Term
from ..physics import dlvo
from .base import Effect


class VanDerWaals(Effect):
    """Hamaker sphere-sphere attraction, paper Eq. 5, in ``pair_style table`` sections.

    V(h) = -(H/6) [2 a1 a2/(h^2 + 2h(a1+a2)) + 2 a1 a2/(h^2 + 2h(a1+a2) + 4 a1 a2)
    + ln((h^2 + 2h(a1+a2))/(h^2 + 2h(a1+a2) + 4 a1 a2))], h = r - a1 - a2 (m), H = particles.hamaker_J (J).
    Below h_min (numerics.h_min_nm) the force is held at F(h_min) and the energy continued linearly
    (epd.physics.dlvo). Tables end where the omitted work drops below
    numerics.cutoff_tolerance_kT (epd.pair_potential). With double_layer, one table per
    type pair holds vdW + EDL; LAMMPS units: r um, E 1e-15 J, F 1e-9 N.
    """

    name = "van_der_waals"
    order = 10

    def pair_terms(self, s1, s2, medium) -> tuple[Term, ...]:
        a1, a2, H, hmin = s1.radius_m, s2.radius_m, medium.hamaker_J, medium.h_min_m
        return (Term(self.name, lambda h: dlvo.vdw_energy(h, a1, a2, H, hmin),
                     lambda h: dlvo.vdw_force(h, a1, a2, H, hmin)),)

    def wall_terms(self, s, wall, medium) -> tuple[Term, ...]:
        a, H, hmin = s.radius_m, wall.hamaker_J, medium.h_min_m
        return (Term(self.name, lambda h: dlvo.vdw_energy_sphere_plate(h, a, H, hmin),
                     lambda h: dlvo.vdw_force_sphere_plate(h, a, H, hmin)),)

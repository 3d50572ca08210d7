"""The cathode: the plane y = 0, hard wall, optionally with sphere-plate DLVO."""

from __future__ import annotations

from ..errors import InputError
from ..fields import F
from ..pair_potential import WallState
from .base import Effect


class Electrode(Effect):
    """The cathode plane y = 0 (deposition electrode).

    Always a reflecting backstop ``fix wall/reflect ylo EDGE`` (no particle is lost through the cathode);
    with effect contact, Hertz contact with the wall (``fix wall/gran``, in the contact section).
    ``dlvo: true`` adds the sphere-plate DLVO force (epd.physics.dlvo, h = y - a in m, F in N, + = away):
    vdW F = -(2/3) H a^3/(h^2 (h + 2a)^2) and EDL F = kappa 4 pi eps0 eps_r a zeta_p zeta_w exp(-kappa h),
    the total held at its h_min value below h_min (as the pair tables), tabulated per atom type (state bin x
    size class) to numerics.table_tolerance as ``fix wall/table`` (near and far tables, like the pairs).
    zeta_w = ``zeta_mV``: under current the cathode is negatively charged; the paper gives no value, the
    default -30 mV (the magnitude of the particles' zeta below pH 5, opposite sign) is an assumption.
    """

    name = "electrode"
    order = 90
    parameters = {
        "dlvo": F("bool", False, "add the sphere-plate DLVO force of the cathode (needs effect contact)"),
        "zeta_mV": F("float", -30.0, "zeta (diffuse-layer) potential of the cathode in the EDL term; negative: a "
                     "cathode under current is negatively charged (value assumed, the paper gives none)", "mV",
                     -300, 300),
        "hamaker_J": F("float_or_auto", "auto", "Hamaker constant particle/water/cathode; 'auto' = "
                       "particles.hamaker_J", "J", 0, 1e-18),
    }

    closes_cathode = True

    def to_lammps(self, ctx) -> str:
        lines = ["fix cathode all wall/reflect ylo EDGE"]
        if self.params["dlvo"]:
            lines.append("# sphere-plate DLVO: see the section 'electrode tables' (the sum of the pair effects' "
                         "wall terms)")
        return self.section("cathode wall", lines)

    def wall_state(self, model):
        if not self.params["dlvo"]:
            return None
        if "contact" not in model.names:
            raise InputError("effects.electrode.dlvo", True, "false, or add effect contact: the Hertz wall contact "
                             "holds particles against the sphere-plate attraction (without it they sink into the "
                             "cathode)")
        if not model.pair_effects:
            raise InputError("effects.electrode.dlvo", True, "false, or add an effect with pair terms (van_der_waals, "
                             "double_layer, ...): the sphere-plate terms follow the pair terms the scene has")
        H = model.data["particles"]["hamaker_J"] if self.params["hamaker_J"] == "auto" else float(self.params["hamaker_J"])
        return WallState(self.params["zeta_mV"] * 1e-3, H)

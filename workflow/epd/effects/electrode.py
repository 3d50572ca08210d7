"""The cathode: the plane y = 0, hard wall, optionally with sphere-plate DLVO."""

from __future__ import annotations

from ..scene import F
from .base import Effect


class Electrode(Effect):
    """The cathode plane y = 0 (deposition electrode).

    Always a reflecting backstop ``fix wall/reflect ylo EDGE`` (no particle is lost through the cathode);
    with effect contact, Hertz contact with the wall (``fix wall/gran``, in the contact section).
    ``dlvo: true`` adds the sphere-plate DLVO force: vdW V = -(H/6)[a/h + a/(h + 2a) + ln(h/(h + 2a))] and
    EDL V = 4 pi eps0 eps_r a psi_p psi_w exp(-kappa h) (epd.physics.dlvo, h = y - a, m; J), as
    ``fix wall/table`` per atom type (dynamic groups follow the type changes of the callback, every step).
    """

    name = "electrode"
    parameters = {
        "dlvo": F("bool", False, "add the sphere-plate DLVO force of the cathode"),
        "psi_mV": F("float", 0.0, "surface potential of the cathode for the EDL term", "mV", -300, 300),
    }

    def to_lammps(self, ctx) -> str:
        lines = ["fix cathode all wall/reflect ylo EDGE"]
        if self.params["dlvo"]:
            lines += ctx.wall_table_lines(self.params)
        return self.section("cathode wall", lines)

"""epd: simulation workflow for electrophoretic deposition (EPD) of colloidal ceramics.

Physics lives in :mod:`epd.physics` (pure numpy, SI units); LAMMPS decks are
generated from scenes; analysis of dumps lives in :mod:`epd.analysis`.
The documentation site (``make docs``, sources in docs/) has the guide, the physics and this API.
"""

__version__ = "0.1.0"

"""epd: simulation workflow for electrophoretic deposition (EPD) of colloidal ceramics.

Physics lives in :mod:`epd.physics` (pure numpy, SI units); LAMMPS decks are
generated from scenes; analysis of dumps lives in :mod:`epd.analysis`.
See ``../shared/physics.md`` in the project documents and the README.
"""

__version__ = "0.1.0"

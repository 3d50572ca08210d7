"""Analysis of LAMMPS dumps (MDAnalysis ``LAMMPSDUMP`` reader): deposit, packing, order, clusters, state.

Public API: each analysis is an MDAnalysis ``AnalysisBase`` (see :mod:`.base`): it takes a
``Universe`` or ``AtomGroup`` read from a LAMMPS dump (a selection analyses only its atoms), a
:class:`DumpTrajectory`, a dump path or a list of :class:`Frame`; ``run(start, stop, step, frames,
verbose)`` returns the analysis; per-frame results are numpy arrays on ``.results``::

    import MDAnalysis as mda
    from epd.analysis import DepositAnalysis, PackingDensity, Region

    u = mda.Universe("run/dump.lammpstrj", format="LAMMPSDUMP")   # run.json beside it: units, dt, interaction
    a = DepositAnalysis(u).run(verbose=True)                         # everything, one pass
    a.final["packing_density"], a.final["psi6"], a.final["state"], a.t_c_s

    # one quantity, of a region the user names (absolute coordinates in m)
    phi = PackingDensity(u, selection=Region(y_min_m=2e-6, y_max_m=8e-6)).run().results.packing_density

Modules: :mod:`.dump` (reading, units, corrupt frames), :mod:`.laguerre` (power tessellation),
:mod:`.neighbors`, :mod:`.deposit` (deposit, front, band, regions), :mod:`.packing`,
:mod:`.order` (psi6, Q6), :mod:`.profiles`, :mod:`.bonds` (DLVO well of each pair),
:mod:`.clusters` (sizes, fractal dimension), :mod:`.state` (stable / flocculated / coagulated,
t_c), :mod:`.pipeline` (all at once, JSON and CSV). The criteria are in the module docstrings
and in docs/analysis.md.
"""

from .base import AnalysisGroup, FrameAnalysis, FrameSource, run_analyses
from .bonds import BondClassifier, Bonds
from .clusters import Clusters
from .deposit import Deposit, DepositSettings, Region, find_deposit
from .dump import DumpFrameError, DumpTrajectory, Frame, Interaction, open_dump, write_dump
from .neighbors import NeighborList, local_density, neighbor_list
from .order import BondOrder
from .packing import PackingDensity, packing_density
from .pipeline import DepositAnalysis
from .profiles import Profiles
from .state import STATES, CoagulationTime, StateCriteria, SuspensionState

__all__ = [
    "AnalysisGroup", "BondClassifier", "BondOrder", "FrameSource", "Bonds", "Clusters", "CoagulationTime", "Deposit", "DepositAnalysis",
    "DepositSettings", "DumpFrameError", "DumpTrajectory", "Frame", "FrameAnalysis", "Interaction",
    "NeighborList", "PackingDensity", "Profiles", "Region", "STATES", "StateCriteria", "SuspensionState",
    "find_deposit", "local_density", "neighbor_list", "open_dump", "packing_density", "run_analyses",
    "write_dump",
]

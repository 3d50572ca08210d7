"""Base class of the frame analyses: MDAnalysis :class:`~MDAnalysis.analysis.base.AnalysisBase`.

Every analysis takes an MDAnalysis ``Universe`` or ``AtomGroup`` read from a LAMMPS dump (a
selection analyses only its atoms), a :class:`~epd.analysis.dump.DumpTrajectory`, a dump path,
or a sequence of :class:`~epd.analysis.dump.Frame` objects; ``run(start, stop, step, frames,
verbose)`` is MDAnalysis' (with its progress bar); ``.frames`` and ``.times`` (s; NaN when dt is
unknown) are arrays of the analysed frames, and the per-frame outputs are numpy arrays on
``.results`` (an MDAnalysis :class:`~MDAnalysis.analysis.results.Results`), each of length
``n_frames``, with ``results.frame``, ``results.step`` and ``results.time_s``. Per-particle
arrays are kept for the *last* frame only (``results.last_*``), so memory does not grow with the
number of frames.

How a Universe is read: MDAnalysis moves the box to the origin and knows no radii, SI units,
periodic flags or run metadata. The analysis therefore reads the same file again through
:class:`~epd.analysis.dump.DumpTrajectory` (same atom order: both sort by id), which yields
:class:`~epd.analysis.dump.Frame` objects in SI with radii, the box corner, the periodic flags and
the run.json (units, dt, interaction, cathode); reading options (``length_unit``, ``dt_s``,
``radius_m``, ``interaction``, ``cathode``, ``run_json``) are keyword arguments of every
analysis. The frame in ``_single_frame`` is ``self._frame`` (= ``self._ts``).

Chosen otherwise than MDAnalysis: a truncated or corrupt frame ends the run *after* concluding
on the good frames (``.error`` holds the :class:`~epd.analysis.dump.DumpFrameError`; it is raised
unless ``run(on_error="keep")``); several analyses share one pass over the dump and one per-frame
cache (neighbours, cells, bonds) through :func:`run_analyses` or
:class:`~epd.analysis.pipeline.DepositAnalysis`. Only the serial backend is supported.
"""

from __future__ import annotations

import numbers

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase
from MDAnalysis.coordinates.base import ProtoReader

from ..errors import InputError
from .dump import DumpFrameError, DumpTrajectory, Frame

ON_ERROR = ("raise", "keep")
#: keyword options an analysis passes on to :class:`DumpTrajectory` when it opens a dump itself
READER_OPTIONS = ("run_json", "length_unit", "dt_s", "radius_m", "dimension", "interaction", "cathode")


class FrameSource:
    """SI frames of a :class:`DumpTrajectory` (or of a list of :class:`Frame`), restricted to
    ``indices`` (an AtomGroup's atoms) when given. To ``AnalysisBase`` it looks like an MDAnalysis
    reader: ``len``, ``check_slice_indices`` and ``source[slice | int array | bool mask]``."""

    transformations = ()

    def __init__(self, trajectory, indices=None):
        self.trajectory = trajectory
        self.indices = None if indices is None else np.asarray(indices, dtype=np.int64)
        self.error: DumpFrameError | None = None

    @property
    def n_frames(self) -> int:
        return len(self.trajectory)

    def __len__(self) -> int:
        return self.n_frames

    check_slice_indices = ProtoReader.check_slice_indices

    def read(self, k: int) -> Frame:
        if isinstance(self.trajectory, DumpTrajectory):
            f = self.trajectory.read(int(k))
        else:
            f = self.trajectory[int(k)]
        return f if self.indices is None else f.subset(self.indices)

    def __getitem__(self, item) -> _Sliced:
        if isinstance(item, numbers.Integral):
            item = [item]
        if isinstance(item, slice):
            ks = np.arange(self.n_frames)[item]
        else:
            arr = np.asarray(item)
            if arr.dtype == bool:
                if arr.size != self.n_frames:
                    raise InputError("frames", f"a mask of {arr.size} values", f"{self.n_frames} booleans")
                ks = np.nonzero(arr)[0]
            else:
                ks = arr.astype(np.int64).ravel()
                if ks.size and (ks.min() < -self.n_frames or ks.max() >= self.n_frames):
                    raise InputError("frames", ks.tolist()[:8], f"frame numbers in 0..{self.n_frames - 1}")
                ks = np.where(ks < 0, ks + self.n_frames, ks)
        return _Sliced(self, ks)

    def end_error(self, last_k: int | None):
        """The scan's error when the requested frames reach the first bad frame."""
        err = getattr(self.trajectory, "error", None)
        if err is not None and last_k is not None and last_k + 1 >= err.frame:
            return err
        return None


class _Sliced:
    """Frames ``ks`` of a source; a bad frame stops the iteration and is kept on ``.error``."""

    def __init__(self, source: FrameSource, ks):
        self.source, self.ks = source, np.asarray(ks, dtype=np.int64)
        self.error: DumpFrameError | None = None
        self.done: list[Frame] = []

    def __len__(self) -> int:
        return int(self.ks.size)

    def __iter__(self):
        for k in self.ks:
            try:
                f = self.source.read(k)
            except DumpFrameError as exc:
                self.error = exc
                return
            self.done.append((f.index, f.step, f.time_s))
            yield f
        if self.error is None:
            self.error = self.source.end_error(int(self.ks.max()) if self.ks.size else None)


def as_source(obj, **reader) -> FrameSource:
    """The :class:`FrameSource` of a Universe, AtomGroup, DumpTrajectory, path, Frame or frames."""
    unknown = set(reader) - set(READER_OPTIONS)
    if unknown:
        raise InputError("analysis option", sorted(unknown)[0], f"one of {READER_OPTIONS} (or the analysis' own)")
    if isinstance(obj, FrameSource):
        return obj
    if isinstance(obj, (str, bytes)) or hasattr(obj, "__fspath__"):
        return FrameSource(DumpTrajectory(obj, **reader))
    if isinstance(obj, DumpTrajectory):
        return FrameSource(obj)
    if isinstance(obj, Frame):
        return FrameSource([obj])
    universe = getattr(obj, "universe", None)
    if universe is not None and hasattr(universe, "trajectory"):  # Universe or AtomGroup
        from MDAnalysis.coordinates.LAMMPS import DumpReader

        reader_obj = universe.trajectory
        if not isinstance(reader_obj, DumpReader):
            raise InputError("universe", type(reader_obj).__name__,
                             "a Universe read from a LAMMPS text dump (format='LAMMPSDUMP')")
        traj = DumpTrajectory(reader_obj.filename, **reader)
        if traj.n_atoms != universe.atoms.n_atoms:
            raise InputError("universe", f"{universe.atoms.n_atoms} atoms",
                             f"the {traj.n_atoms} atoms of {reader_obj.filename}")
        indices = None if obj is universe else np.asarray(obj.indices)
        if indices is not None and indices.size == universe.atoms.n_atoms and np.all(indices == np.arange(indices.size)):
            indices = None  # u.atoms: all atoms in order
        if indices is not None and indices.size == 0:
            raise InputError("atomgroup", "empty", "a selection with at least one atom")
        return FrameSource(traj, indices)
    try:
        frames = list(obj)
    except TypeError:
        raise InputError("trajectory", type(obj).__name__,
                         "a Universe or AtomGroup, a DumpTrajectory, a dump path or a sequence of Frame") from None
    if not all(isinstance(f, Frame) for f in frames):
        raise InputError("trajectory", "a sequence of non-Frame objects", "a sequence of Frame")
    return FrameSource(frames)


class FrameAnalysis(AnalysisBase):
    """Base of the analyses (an MDAnalysis ``AnalysisBase``); see the module docstring.

    ``trajectory``: Universe, AtomGroup, :class:`DumpTrajectory`, dump path, Frame or frames;
    ``verbose``: MDAnalysis' progress bar; ``reader``: :data:`READER_OPTIONS` for a path or
    Universe (see :class:`DumpTrajectory`).
    """

    def __init__(self, trajectory, verbose: bool = False, **reader):
        source = as_source(trajectory, **reader)
        super().__init__(source, verbose=verbose)
        self.source = source
        self.trajectory = source.trajectory
        self.error: DumpFrameError | None = None
        self._ran = False

    @property
    def _frame(self) -> Frame:
        return self._ts

    # --- hooks (MDAnalysis names) ------------------------------------------------------
    def _prepare(self):
        """Allocate (called once before the first frame)."""

    def _single_frame(self):
        """Accumulate ``self._frame``."""
        raise NotImplementedError

    def _conclude(self):
        """Normalise (called once after the last good frame)."""

    # --- driver ------------------------------------------------------------------------
    def _compute(self, indexed_frames, verbose=None, *, progressbar_kwargs=None):
        self._ts = None
        super()._compute(indexed_frames, verbose, progressbar_kwargs=progressbar_kwargs)
        self._finish_frames(self._sliced_trajectory)
        return self

    def _finish_frames(self, sliced: _Sliced):
        """Trim to the frames actually read; common per-frame results; the error, if any."""
        done = sliced.done
        k = len(done)
        self.n_frames = k
        self.frames = np.array([d[0] for d in done], dtype=int)
        self.times = np.array([np.nan if d[2] is None else d[2] for d in done], dtype=float)
        self.results.frame = self.frames.copy()
        self.results.step = np.array([d[1] for d in done], dtype=np.int64)
        self.results.time_s = self.times.copy()
        self.error = sliced.error
        self._ts = None

    def run(self, start=None, stop=None, step=None, frames=None, verbose=None, *, on_error="raise", **kwargs):
        """Analyse frames ``[start:stop:step]`` (or the frame numbers / mask ``frames``); returns self.

        A truncated or corrupt frame ends the run after concluding on the frames before it
        (``.error``); it is then raised (``on_error="raise"``) or only kept (``"keep"``).
        """
        if on_error not in ON_ERROR:
            raise InputError("on_error", on_error, f"one of {ON_ERROR}")
        _check_slice(start, stop, step)
        backend = kwargs.get("backend")
        if backend not in (None, "serial"):
            raise InputError("backend", backend, "'serial' (analyses share per-frame caches)")
        super().run(start=start, stop=stop, step=step, frames=frames, verbose=verbose, **kwargs)
        self._ran = True
        if self.error is not None and on_error == "raise":
            raise self.error
        return self

    def _check_ran(self):
        if not self._ran:
            raise RuntimeError(f"{type(self).__name__}: call run() before reading results")


def _check_slice(start, stop, step):
    for name, v in (("start", start), ("stop", stop), ("step", step)):
        if v is not None and not isinstance(v, numbers.Integral):
            raise InputError(name, v, "an integer frame index (or None)")
    if step is not None and step <= 0:
        raise InputError("step", step, "an integer >= 1 (every step-th frame)")
    if start is not None and stop is not None and start >= 0 and stop >= 0 and start > stop:
        raise InputError("start", start, f"<= stop = {stop}")


class AnalysisGroup(FrameAnalysis):
    """Several analyses of one source in one pass (each frame is read once, caches shared)."""

    def __init__(self, analyses, verbose: bool = False):
        analyses = list(analyses)
        if not analyses:
            raise InputError("analyses", "none", "at least one analysis")
        src = analyses[0].source
        if any(a.source is not src for a in analyses):
            raise InputError("analyses", "different trajectories", "analyses of one trajectory object")
        super().__init__(src, verbose=verbose)
        self.analyses = analyses

    def _prepare(self):
        for a in self.analyses:
            a.n_frames = self.n_frames
            a._prepare()

    def _single_frame(self):
        for a in self.analyses:
            a._ts = self._ts
            a._frame_index = self._frame_index
            a._single_frame()

    def _finish_frames(self, sliced):
        super()._finish_frames(sliced)
        for a in self.analyses:
            a._finish_frames(sliced)

    def _conclude(self):
        for a in self.analyses:
            a._conclude()
            a._ran = True


def run_analyses(analyses, start=None, stop=None, step=None, frames=None, verbose=None, on_error="raise"):
    """Run several analyses of the same trajectory in one pass; returns the frame error or None.

    A :class:`DumpFrameError` (truncated or corrupt frame) ends the pass: every analysis is
    concluded on the frames before it and gets ``.error``; then the error is raised
    (``on_error="raise"``) or only returned (``"keep"``).
    """
    group = AnalysisGroup(analyses)
    group.run(start, stop, step, frames=frames, verbose=verbose, on_error=on_error)
    return group.error

"""Base class of the frame analyses, in the style of MDAnalysis's ``AnalysisBase``.

An analysis checks its settings in ``__init__``, allocates in ``_prepare``, accumulates one
frame in ``_single_frame`` (the current frame is ``self._frame``, its position in the run
``self._frame_index``), and normalises in ``_conclude``; outputs live on ``self.results``
(an MDAnalysis :class:`~MDAnalysis.analysis.results.Results`: a dict with attribute access);
``run()`` returns the analysis. Every analysis has ``results.frame`` (frame numbers in the dump),
``results.step`` and ``results.time_s`` (NaN when dt is unknown). Per-frame series have length ``n_frames``; per-particle arrays
are kept for the *last* frame only (``results.last_*`` or documented as such), so memory does not
grow with the number of frames.

Chosen otherwise than MDAnalysis: the classes do not subclass ``AnalysisBase`` because (1) they
work on :class:`~epd.analysis.dump.Frame` objects in SI with radii and periodic flags, which the
dump wrapper builds from the MDAnalysis timestep; (2) several analyses share one pass over the
dump (:func:`run_analyses`) and one per-frame cache (neighbours, cells, bonds), the dump parser
being the slow part; (3) a corrupt frame stops the run *after* concluding on the good frames.
"""

from __future__ import annotations

import numpy as np
from MDAnalysis.analysis.results import Results

from ..errors import InputError
from .dump import DumpFrameError, DumpTrajectory, Frame

ON_ERROR = ("raise", "keep")


class FrameAnalysis:
    """Base of the analyses. ``trajectory`` is a :class:`DumpTrajectory`, a dump path, or a
    sequence of :class:`Frame` objects (e.g. built with :meth:`Frame.from_arrays`)."""

    def __init__(self, trajectory):
        if isinstance(trajectory, (str, bytes)) or hasattr(trajectory, "__fspath__"):
            trajectory = DumpTrajectory(trajectory)
        elif isinstance(trajectory, Frame):
            trajectory = [trajectory]
        self.trajectory = trajectory
        self.results = Results()
        self.error: DumpFrameError | None = None
        self._ran = False

    # --- hooks -------------------------------------------------------------------------
    def _prepare(self):
        """Allocate (called once before the first frame)."""

    def _single_frame(self):
        """Accumulate ``self._frame``."""
        raise NotImplementedError

    def _conclude(self):
        """Normalise (called once after the last good frame)."""

    # --- driver ------------------------------------------------------------------------
    def run(self, start=None, stop=None, step=None, on_error="raise"):
        """Analyse frames ``[start:stop:step]``; see :func:`run_analyses`. Returns self."""
        run_analyses([self], start=start, stop=stop, step=step, on_error=on_error)
        return self

    def _check_ran(self):
        if not self._ran:
            raise RuntimeError(f"{type(self).__name__}: call run() before reading results")


def _frames(trajectory, start, stop, step):
    if isinstance(trajectory, DumpTrajectory):
        return trajectory.iter_frames(start, stop, step), trajectory.frame_indices(start, stop, step)
    frames = list(trajectory)[slice(start, stop, step)]
    return iter(frames), range(len(frames))


def run_analyses(analyses, start=None, stop=None, step=None, on_error="raise"):
    """Run several analyses of the same trajectory in one pass (each frame is read once).

    A :class:`DumpFrameError` (truncated or corrupt frame) ends the pass: every analysis is
    concluded on the frames before it and gets ``.error``; then the error is raised
    (``on_error="raise"``) or only stored (``"keep"``). Returns the error or None.
    """
    if on_error not in ON_ERROR:
        raise InputError("on_error", on_error, f"one of {ON_ERROR}")
    analyses = list(analyses)
    if not analyses:
        return None
    traj = analyses[0].trajectory
    if any(a.trajectory is not traj for a in analyses):
        raise InputError("analyses", "different trajectories", "analyses of one trajectory object")
    it, indices = _frames(traj, start, stop, step)
    for a in analyses:
        a.n_frames_requested = len(indices)
        a.frames = []
        a.steps = []
        a.times = []
        a._prepare()
    error = None
    k = 0
    while True:
        try:
            frame = next(it)
        except StopIteration:
            break
        except DumpFrameError as exc:
            error = exc
            break
        for a in analyses:
            a._frame = frame
            a._frame_index = k
            a.frames.append(frame.index)
            a.steps.append(frame.step)
            a.times.append(frame.time_s)
            a._single_frame()
        k += 1
    for a in analyses:
        a.n_frames = k
        a._frame = None
        a.results.frame = np.asarray(a.frames, dtype=int)
        a.results.step = np.asarray(a.steps, dtype=np.int64)
        a.results.time_s = np.array([np.nan if t is None else t for t in a.times], dtype=float)
        a._conclude()
        a.error = error
        a._ran = True
    if error is not None and on_error == "raise":
        raise error
    return error

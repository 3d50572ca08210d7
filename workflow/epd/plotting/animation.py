"""Animated GIF of a run's deposition, drawn frame by frame from the dump.

Frames are read lazily and rendered one at a time on an Agg canvas; each rendered picture is
reduced to a 256-colour palette image. Pillow writes a GIF only once it has all pictures, so the
pictures themselves (not the particle data) are held: ``max_frames`` (default 150) bounds them
by taking every k-th dump frame.
"""

from __future__ import annotations

import numpy as np
from PIL import Image

from ..errors import InputError
from .common import atomic_write, check_path, new_figure
from .snapshot import draw_frame


def animate(trajectory, path, coloring: str = "deposit", max_frames: int = 150, fps: float = 8.0,
            width_in: float = 4.0, dpi: int = 90, classifier=None, settings=None):
    """Write ``path`` (.gif) from a :class:`~epd.analysis.DumpTrajectory`; returns (path, frames drawn)."""
    path = check_path(path, (".gif",))
    if not (isinstance(max_frames, int) and max_frames >= 1):
        raise InputError("max_frames", max_frames, "an integer >= 1")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError("fps", fps, "frames per second > 0")
    n = len(trajectory)
    step = max(1, int(np.ceil(n / max_frames)))
    pictures = []
    error = None
    it = trajectory.iter_frames(step=step)
    while True:
        try:
            f = next(it)
        except StopIteration:
            break
        except Exception as exc:  # a corrupt frame: keep what was drawn
            error = exc
            break
        aspect = float(f.box_length_m[1] / f.box_length_m[0])
        fig = new_figure(width_in, min(width_in * aspect + 0.9, 10.0), dpi=dpi)
        ax = fig.add_subplot(1, 1, 1)
        draw_frame(ax, f, coloring, classifier, settings)
        ax.set_title(f"frame {f.index}" + ("" if f.time_s is None else f", t = {f.time_s:.3g} s"), fontsize=8)
        fig.tight_layout()
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())
        pictures.append(Image.fromarray(rgba[..., :3].copy()).quantize(colors=256))
    if not pictures:
        raise InputError("dump", str(getattr(trajectory, "path", "")), f"at least one readable frame ({error})")
    atomic_write(path, lambda tmp: pictures[0].save(tmp, format="GIF", save_all=True, append_images=pictures[1:],
                                                    duration=int(1000 / fps), loop=0))
    return path, len(pictures), error

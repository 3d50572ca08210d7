"""``epd figure`` (epd.commands.figure) and the plotting modules behind it: every figure from one
command, PNG and PDF by extension, GIF for the animation, particles drawn to scale."""

import numpy as np
import pytest
from analysis_synthetic import A, dla, dump_2d, hex_deposit, write_run_json
from PIL import Image

from epd.analysis import DumpTrajectory
from epd.cli import main
from epd.plotting.common import new_figure
from epd.plotting.snapshot import draw_frame


@pytest.fixture(scope="module")
def run_dump(tmp_path_factory):
    """A deposit with DLA clusters arriving over 4 frames (1/kappa = 2.7 nm: coagulating)."""
    folder = tmp_path_factory.mktemp("fig")
    write_run_json(folder, dt_s=1e-4, debye_length_m=2.7e-9)
    p, lx = hex_deposit(20, 6)
    cl = dla(60, seed=1) + [lx / 2, 40 * A]
    frames = []
    for k in range(4):
        loose = np.column_stack([np.linspace(2 * A, lx - 2 * A, 12), np.full(12, 25 * A)])
        loose[: 3 * k, 1] = 80 * A  # some singlets move away
        frames.append((100 * k, np.vstack([p, cl % [lx, np.inf], loose]), A, None))
    return dump_2d(folder / "dump.lammpstrj", frames, lx, 90 * A)


@pytest.mark.parametrize("ext", [".png", ".pdf"])
def test_zeta_and_ph(tmp_path, ext, capsys):
    assert main(["figure", "zeta", "-o", str(tmp_path / f"z{ext}")]) == 0
    assert main(["figure", "ph", "--ph0", "4.3", "--mg-mM", "0.02", "-o", str(tmp_path / f"p{ext}")]) == 0
    for name in ("z", "p"):
        data = (tmp_path / f"{name}{ext}").read_bytes()
        assert data[:4] == (b"\x89PNG" if ext == ".png" else b"%PDF")


@pytest.mark.parametrize("kind,extra", [
    ("snapshot", ["--color", "bond"]), ("snapshot", ["--color", "psi6"]), ("snapshot", ["--color", "density"]),
    ("profiles", []), ("timeseries", []),
])
def test_dump_figures(run_dump, tmp_path, kind, extra, capsys):
    out = tmp_path / f"{kind}.png"
    assert main(["figure", kind, str(run_dump), *extra, "-o", str(out)]) == 0
    with Image.open(out) as im:
        assert im.size[0] > 300 and im.size[1] > 300


def test_fig3_three_panels(run_dump, tmp_path, capsys):
    out = tmp_path / "fig3.pdf"
    d = str(run_dump)
    assert main(["figure", "snapshot", d, d, d, "--titles", "a", "b", "c", "--frame", "0", "-o", str(out)]) == 0
    assert out.read_bytes()[:4] == b"%PDF"


def test_animation(run_dump, tmp_path, capsys):
    out = tmp_path / "run.gif"
    assert main(["figure", "animation", str(run_dump), "--max-frames", "3", "-o", str(out)]) == 0
    with Image.open(out) as im:
        assert im.n_frames == 2  # 4 dump frames, at most 3 pictures: every 2nd frame


def test_particles_are_drawn_to_scale(run_dump):
    f = DumpTrajectory(run_dump).read(0)
    fig = new_figure()
    ax = fig.add_subplot(1, 1, 1)
    draw_frame(ax, f, "deposit")
    coll = ax.collections[0]
    assert coll._units == "xy"  # widths in data units (um)
    np.testing.assert_allclose(coll._widths * 2, 2 * A * 1e6, rtol=1e-6)  # stored as half-widths


def test_bad_output_and_frame(run_dump, tmp_path, capsys):
    assert main(["figure", "zeta", "-o", str(tmp_path / "z.jpg")]) == 2
    assert ".png or .pdf" in capsys.readouterr().err
    assert main(["figure", "snapshot", str(run_dump), "--frame", "9", "-o", str(tmp_path / "s.png")]) == 2
    assert "--frame" in capsys.readouterr().err
    assert main(["figure", "animation", str(run_dump), "-o", str(tmp_path / "a.png")]) == 2

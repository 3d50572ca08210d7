"""Reading dumps (epd.analysis.dump): units, run.json, periodic flags, corrupt and truncated files."""

import json

import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, hex_deposit, write_run_json

from epd.analysis import DepositAnalysis, DumpFrameError, DumpTrajectory, PackingDensity
from epd.analysis.dump import write_dump
from epd.errors import InputError


def _frames(n, p, extra=None):
    return [(1000 * k, p + [0.0, 0.0], A, extra) for k in range(n)]


@pytest.fixture
def hex_dump(tmp_path):
    p, lx = hex_deposit(10, 8)
    path = tmp_path / "dump.lammpstrj"
    dump_2d(path, _frames(5, p), lx, 30 * A)
    return path, p, lx


def test_units_time_and_box_from_run_json(hex_dump):
    path, p, lx = hex_dump
    write_run_json(path.parent, dt_s=2e-6, dimension=2, zeta_V=0.03, debye_length_m=20e-9)
    tr = DumpTrajectory(path)
    assert tr.run_json_path is not None and tr.dimension == 2 and tr.n_frames == 5 and tr.error is None
    assert tr.periodic.tolist() == [True, False]  # read from "ITEM: BOX BOUNDS pp ff pp"
    f = tr.read(3)
    assert f.step == 3000 and f.time_s == pytest.approx(3000 * 2e-6)
    np.testing.assert_allclose(f.positions_m, p, rtol=1e-6)  # um -> m, float32 positions
    assert f.box_hi_m[0] == pytest.approx(lx) and f.box_lo_m[1] == 0.0
    assert f.interaction.zeta_V == 0.03 and f.interaction.kappa_per_m == pytest.approx(5e7)
    assert f.interaction.source == "run.json"


def test_arguments_without_run_json(tmp_path):
    p, lx = hex_deposit(6, 4)
    # a dump in nm without radius column, box shifted: positions keep absolute coordinates
    path = tmp_path / "own.dump"
    with open(path, "w") as fh:
        fh.write(f"ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n{len(p)}\nITEM: BOX BOUNDS pp ff pp\n")
        fh.write(f"0 {lx * 1e9}\n-500 {20 * A * 1e9}\n-1 1\nITEM: ATOMS id type x y z\n")
        for k, (x, y) in enumerate(p):
            fh.write(f"{k + 1} 1 {x * 1e9} {y * 1e9} 0\n")
    tr = DumpTrajectory(path, length_unit="nm", dt_s=1e-3, radius_m=A)
    f = tr.read(0)
    assert tr.dimension == 2 and not tr.has_radius
    np.testing.assert_allclose(f.positions_m, p, rtol=1e-6, atol=1e-12)  # the box origin added back
    assert f.box_lo_m[1] == pytest.approx(-500e-9)
    assert f.time_s == pytest.approx(7e-3) and np.all(f.radii_m == A)
    assert PackingDensity(tr, selection="all").run().results.packing_density[0] > 0
    with pytest.raises(InputError, match="length_unit"):
        DumpTrajectory(path, length_unit="furlong")


def test_state_columns_and_diameter(tmp_path):
    p, lx = hex_deposit(6, 4)
    n = len(p)
    extra = {"d_pH": np.full(n, 5.0), "d_zeta_V": np.linspace(0.03, 0.0, n), "d_kappa_per_m": np.full(n, 1e8)}
    path = tmp_path / "d.lammpstrj"
    dump_2d(path, [(0, p, A, extra)], lx, 20 * A)
    f = DumpTrajectory(path).read(0)
    assert set(f.columns) == {"d_pH", "d_zeta_V", "d_kappa_per_m"}
    np.testing.assert_allclose(f.column("d_zeta_V"), extra["d_zeta_V"], rtol=1e-6)
    text = path.read_text().replace(" radius", " diameter")
    (tmp_path / "dia.lammpstrj").write_text(text)
    g = DumpTrajectory(tmp_path / "dia.lammpstrj").read(0)
    np.testing.assert_allclose(g.radii_m, A / 2, rtol=1e-6)


def test_truncated_last_frame_names_file_and_frame(hex_dump):
    path, _, _ = hex_dump
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[: len(lines) - 30]))  # the 5th frame loses 30 atom lines
    tr = DumpTrajectory(path, cathode="ylo")  # no run.json: name the cathode
    assert tr.n_frames == 4 and tr.error.frame == 4
    with pytest.raises(DumpFrameError) as err:
        DepositAnalysis(tr).run()
    msg = str(err.value)
    assert str(path) in msg and "frame 4" in msg and "truncated" in msg
    a = DepositAnalysis(tr).run(on_error="keep")  # the frames before it are analysed
    assert len(a.frames) == 4 and a.error is not None
    assert a.final["deposit_count"] == 80


def test_corrupt_value_inside_a_frame(hex_dump):
    path, _, _ = hex_dump
    lines = path.read_text().splitlines(keepends=True)
    per_frame = len(lines) // 5
    k = 2 * per_frame + 9 + 5  # frame 2, sixth atom line
    parts = lines[k].split()
    parts[2] = "1.2.3e"
    lines[k] = " ".join(parts) + "\n"
    path.write_text("".join(lines))
    tr = DumpTrajectory(path)
    assert tr.error is None  # the structure is fine; the value fails when the frame is parsed
    a = DepositAnalysis(tr).run(on_error="keep")
    assert len(a.frames) == 2
    assert a.error.frame == 2 and "frame 2 (step 2000)" in str(a.error) and str(path) in str(a.error)


def test_missing_lines_in_the_middle_stop_there(hex_dump):
    path, _, _ = hex_dump
    lines = path.read_text().splitlines(keepends=True)
    per_frame = len(lines) // 5
    del lines[per_frame + 20]  # frame 1 has one atom line less: MDAnalysis would misread frames 1..4
    path.write_text("".join(lines))
    tr = DumpTrajectory(path)
    assert tr.n_frames == 1 and tr.error.frame == 1
    assert "79 of 80 atom lines" in str(tr.error)


def test_empty_and_missing_files(tmp_path):
    (tmp_path / "e.dump").write_text("")
    tr = DumpTrajectory(tmp_path / "e.dump")
    assert tr.n_frames == 0 and "no frame" in str(tr.error)
    with pytest.raises(InputError, match="dump"):
        DumpTrajectory(tmp_path / "nope.dump")


def test_3d_dimension_detected(tmp_path):
    rng = np.random.default_rng(0)
    p = rng.random((50, 3)) * 10 * A
    write_dump(tmp_path / "d.dump", [(0, p, A, None)], [0, 0, 0], [10 * A] * 3)
    tr = DumpTrajectory(tmp_path / "d.dump")
    assert tr.dimension == 3 and tr.read(0).positions_m.shape == (50, 3)
    meta = json.dumps({"dimension": 2})
    (tmp_path / "run.json").write_text(meta)
    assert DumpTrajectory(tmp_path / "d.dump").dimension == 2  # run.json wins


def test_memory_does_not_keep_frames(hex_dump):
    path, _, _ = hex_dump
    tr = DumpTrajectory(path)
    frames = tr.iter_frames()
    f0 = next(frames)
    f1 = next(frames)
    assert f0.positions_m is not f1.positions_m and f0.index == 0 and f1.index == 1
    assert not hasattr(tr, "_frames")


def test_atom_types_are_read_per_frame(tmp_path):
    """With electrolysis the atom type is the state bin, changed by the callback during the run: each frame's
    bonds are judged with that frame's types (MDAnalysis' topology keeps only the first frame's)."""
    from epd.analysis.bonds import BondClassifier

    bins = [[0.035, 1 / 38e-9], [0.035, 1 / 10e-9]]  # bin 0: stable (no bond at 60 nm); bin 1: flocculated
    meta = json.loads(write_run_json(tmp_path, debye_length_m=38e-9).read_text())
    meta["interaction"]["state_bins"] = bins
    (tmp_path / "run.json").write_text(json.dumps(meta))
    pos = np.array([[10 * A, 10 * A], [10 * A + 2 * A + 60e-9, 10 * A]])
    path = dump_2d(tmp_path / "dump.lammpstrj", [(0, pos, A, {"type": [1, 1]}), (10, pos, A, {"type": [2, 1]}),
                                                 (20, pos, A, {"type": [2, 2]})], 40 * A, 40 * A)
    frames = list(DumpTrajectory(path))
    assert [list(f.types) for f in frames] == [["1", "1"], ["2", "1"], ["2", "2"]]
    kinds = [BondClassifier().classify(f).counts() for f in frames]
    assert [k["secondary"] for k in kinds] == [0, 0, 1]  # the 60 nm gap is in the well of bin 1 only
    assert kinds[0]["none"] == 1

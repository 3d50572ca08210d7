"""The analyses as MDAnalysis users call them (Universe, AtomGroup selection, run(frames=..., verbose=True))
give the numbers of ``epd analyze``; dumps of other people's runs get no guessed parameters."""

import json

import MDAnalysis as mda
import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, hex_deposit, write_run_json
from MDAnalysis.analysis.base import AnalysisBase

from epd.analysis import (
    BondOrder,
    Clusters,
    CoagulationTime,
    Deposit,
    DepositAnalysis,
    PackingDensity,
    SuspensionState,
    write_dump,
)
from epd.cli import main
from epd.errors import InputError

KEYS = ("packing_density", "psi6", "deposit_count", "state", "coordination_mean", "f_primary", "f_secondary",
        "front_mean_m", "n_band", "n_clusters", "order_local_mean")


def _same(a, b):
    return a == b if isinstance(b, str) or b is None else a == pytest.approx(b, rel=1e-12, abs=0)


def _universe(path):
    with pytest.warns(UserWarning):  # MDAnalysis: guessed masses, no dt (the user's own Universe)
        return mda.Universe(str(path), format="LAMMPSDUMP")


@pytest.fixture
def run_folder(tmp_path):
    """A deposit of 200 (hexagonal) and 40 particles ahead of it that approach over 4 frames; with run.json."""
    p, lx = hex_deposit(20, 10)
    rng = np.random.default_rng(4)
    susp0 = np.column_stack([rng.uniform(0, lx, 40), np.linspace(30 * A, 70 * A, 40)])
    frames = [(100 * k, np.vstack([p, susp0 - [0, 4 * A * k]]), A, None) for k in range(4)]
    folder = tmp_path / "run"
    folder.mkdir()
    write_run_json(folder, dt_s=1e-5, debye_length_m=10e-9)
    dump_2d(folder / "dump.lammpstrj", frames, lx, 80 * A)
    return folder, frames, lx


def _cli_json(capsys, *argv):
    assert main(["analyze", *map(str, argv), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_universe_and_frames_give_the_numbers_of_epd_analyze(run_folder, capfd):
    folder, _, _ = run_folder
    dump = folder / "dump.lammpstrj"
    doc = _cli_json(capfd, dump)
    u = _universe(dump)
    a = DepositAnalysis(u).run(frames=[1, 3], verbose=True)
    assert "100%" in capfd.readouterr().err  # MDAnalysis' progress bar
    assert isinstance(a, AnalysisBase) and list(a.frames) == [1, 3]
    np.testing.assert_allclose(a.times, [1e-3, 3e-3], rtol=1e-12)
    for row, k in zip(a.rows, (1, 3), strict=True):
        for key in KEYS:
            assert _same(row[key], doc["frames"][k][key]), key
    # the single analyses on the Universe and on u.atoms: per-frame numpy arrays equal to the CLI's
    cli = {key: np.array([f[key] for f in doc["frames"]], dtype=float) for key in ("packing_density", "psi6")}
    for obj in (u, u.atoms):
        phi = PackingDensity(obj).run(verbose=True)
        assert isinstance(phi, AnalysisBase) and isinstance(phi.results.packing_density, np.ndarray)
        np.testing.assert_allclose(phi.results.packing_density, cli["packing_density"], rtol=1e-12)
        psi = BondOrder(obj).run(start=1, step=2)
        np.testing.assert_allclose(psi.results.psi6, cli["psi6"][1::2], rtol=1e-12)
    st = SuspensionState(u).run()
    assert list(st.results.state) == [f["state"] for f in doc["frames"]]
    assert isinstance(st.results.f_primary, np.ndarray) and isinstance(st.results.state, np.ndarray)
    assert CoagulationTime(u).run().results.t_c_s == doc["t_c_s"]


def test_an_atomgroup_analyses_only_its_atoms(run_folder, tmp_path, capsys):
    """A selection gives the numbers of a dump holding only those atoms (same run.json)."""
    folder, frames, lx = run_folder
    u = _universe(folder / "dump.lammpstrj")
    sel = u.select_atoms("id 1:200")  # the deposit, without the suspension
    assert sel.n_atoms == 200
    sub = tmp_path / "sub"
    sub.mkdir()
    write_run_json(sub, dt_s=1e-5, debye_length_m=10e-9)
    dump_2d(sub / "dump.lammpstrj", [(s, p[:200], r, None) for s, p, r, _ in frames], lx, 80 * A)
    doc = _cli_json(capsys, sub / "dump.lammpstrj")
    a = DepositAnalysis(sel).run(frames=[0, 2])
    for row, k in zip(a.rows, (0, 2), strict=True):
        assert row["n_particles"] == 200
        for key in KEYS:
            assert _same(row[key], doc["frames"][k][key]), key
    whole = PackingDensity(u).run(frames=[0]).results.packing_density[0]
    part = PackingDensity(sel, selection="all").run(frames=[0]).results.packing_density[0]
    assert part == pytest.approx(PackingDensity(sub / "dump.lammpstrj", selection="all").run(frames=[0])
                                 .results.packing_density[0], rel=1e-12)
    assert part != pytest.approx(whole)  # the suspension's cells are not in the selection's tessellation
    assert Clusters(sel).run(frames=[0]).results.largest[0] == 200  # the deposit is one contact cluster
    with pytest.raises(InputError, match="atomgroup"):
        PackingDensity(u.select_atoms("id 100000"))


def _hand_written(path, flags="pp pp pp"):
    """A hexagonal monolayer written by hand: ``id type x y z`` in um, no radius, no run.json."""
    d = 0.84  # um: touching at the default 420 nm radius
    nx, ny = 12, 8
    pts = [((i + 0.5 * (j % 2)) * d, j * d * np.sqrt(3) / 2) for j in range(ny) for i in range(nx)]
    lines = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(len(pts)), f"ITEM: BOX BOUNDS {flags}",
             f"0 {nx * d}", f"0 {ny * d * np.sqrt(3) / 2}", "-0.5 0.5", "ITEM: ATOMS id type x y z"]
    lines += [f"{k + 1} 1 {x:.12f} {y:.12f} 0" for k, (x, y) in enumerate(pts)]
    path.write_text("\n".join(lines) + "\n")
    return len(pts)


def test_hand_written_dump_gives_geometry_and_unknown_dlvo(tmp_path, capsys):
    dump = tmp_path / "mine.dump"
    n = _hand_written(dump)
    assert main(["analyze", str(dump), "--json"]) == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)
    fin = doc["final"]
    assert fin["packing_density"] == pytest.approx(np.pi / (2 * np.sqrt(3)), rel=1e-6)  # 0.9069: hexagonal
    assert fin["psi6"] == pytest.approx(1.0, abs=1e-6) and fin["coordination_mean"] == pytest.approx(6.0)
    assert fin["n_band"] == n  # every particle (no cathode, no band)
    assert fin["state"] == "unknown" and fin["f_primary"] is None and fin["n_primary_bonds"] is None
    assert doc["t_c_s"] is None and doc["interaction_known"] is False
    assert fin["largest_cluster"] == n  # clusters by contact distance
    notes = [line for line in cap.err.splitlines() if "note:" in line]
    assert any("DLVO bonds, state and t_c are unknown" in line and "--scene" in line for line in notes)
    assert any("no radius column" in line for line in notes)
    assert all(len(line) < 300 for line in cap.err.splitlines())
    # with the interaction given, the same dump is judged
    doc = _cli_json(capsys, dump, "--zeta-mV", "35", "--debye-length-nm", "38")
    assert doc["final"]["state"] in ("stable", "undetermined", "coagulated") and doc["interaction_known"]


def test_periodic_dump_without_a_wall_has_no_deposit(tmp_path, capsys):
    """A fully periodic run (e.g. a Lennard-Jones fluid of spheres) with a run.json: no cathode, no deposit."""
    folder = tmp_path / "lj"
    folder.mkdir()
    write_run_json(folder, dt_s=1e-5, debye_length_m=38e-9)
    p, lx = hex_deposit(10, 6)
    rng = np.random.default_rng(0)
    pos = np.vstack([p, np.column_stack([rng.uniform(0, lx, 20), rng.uniform(20 * A, 38 * A, 20)])])
    dump = folder / "dump.lammpstrj"
    write_dump(dump, [(0, pos, A, None), (10, pos, A, None)], [0, 0, -A], [lx, 40 * A, A], periodic=(True, True, True))
    assert main(["analyze", str(dump), "--json"]) == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)
    fin = doc["final"]
    assert doc["cathode"] is False
    for key in ("deposit_count", "front_mean_m", "front_max_m", "band_lo_m", "band_hi_m"):
        assert fin[key] is None, key
    assert fin["packing_density"] is not None and fin["n_band"] == len(pos)  # over all particles
    assert fin["state"] != "unknown" and fin["n_zone"] == len(pos)  # judged, over the whole suspension
    assert "no cathode (the y boundary is periodic): no deposit metrics" in cap.err
    res = Deposit(dump).run().results
    assert not res.has_cathode.any() and np.isnan(res.front_mean_m).all()
    with pytest.raises(InputError, match="no cathode"):
        PackingDensity(dump, selection="band").run()
    with pytest.raises(InputError, match="periodic"):
        PackingDensity(dump, cathode="ylo")

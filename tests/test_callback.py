"""epd.callback: the context handlers see, ghost consistency after a type change, exceptions."""

from __future__ import annotations

import numpy as np
import pytest
from test_run import mini_deck

from epd.errors import SimulationError


def _setup_lammps(deck, folder, monkeypatch):
    from epd.lammps_runtime import new_lammps

    monkeypatch.chdir(folder)
    deck.write(folder)
    lmp = new_lammps()
    lmp.commands_string(deck.setup)
    return lmp


@pytest.mark.lammps
@pytest.mark.parametrize("which", [1, 2])
@pytest.mark.parametrize("ghost_sync", [True, False])
def test_type_change_acts_across_the_periodic_boundary_on_the_next_step(tmp_path, monkeypatch, which, ghost_sync):
    """Two particles 0.6 um apart through x = 0 (the periodic boundary): no 1-1 force, a 1-2 repulsion.

    The handler of step 10 makes particle ``which`` type 2. At step 11 (no neighbour-list rebuild in
    between: nothing moved) LAMMPS must apply the 1-2 force to both particles, whichever of them
    changed. Without the ghost update one of the two cases keeps the stale 1-1 interaction.
    """
    from epd.callback import Dispatcher

    k12 = 0.05
    rc = 1.2
    deck = mini_deck(positions=[(0.3, 5.0, 0.0), (11.7, 5.0, 0.0)], lx=12.0, strengths=(0.0, k12, 0.2),
                     rc=rc, wall_k=None, callback_every=10, dump_every=1000)

    def handler(ctx):
        if ctx.step == 10:
            ctx.type[ctx.tag == which] = 2

    lmp = _setup_lammps(deck, tmp_path, monkeypatch)
    disp = Dispatcher(lmp, "epd_callback", [handler], deck.dt_s, ghost_sync=ghost_sync)
    disp.install()
    lmp.command("run 11")
    disp.raise_if_failed()
    assert lmp.extract_global("ntimestep") == 11
    nlocal = lmp.extract_global("nlocal")
    f = lmp.numpy.extract_atom("f", nelem=nlocal, dim=3)
    expected = 2 * k12 * (rc - 0.6)
    seen = np.abs(f[:, 0])
    if ghost_sync:
        np.testing.assert_allclose(seen, expected, rtol=1e-3)  # table interpolation error < 1e-3
        # ghosts carry their owner's type
        nall = nlocal + lmp.extract_global("nghost")
        tags = lmp.numpy.extract_atom("id", nelem=nall)
        types = lmp.numpy.extract_atom("type", nelem=nall)
        for t in (1, 2):
            assert len(set(types[tags == t])) == 1
        assert disp.stats.ghost_updates >= 1
    else:
        # documents the catch: one of the two orders sees no force at all
        if which == 1:
            np.testing.assert_allclose(seen, 0.0, atol=1e-12)
        else:
            np.testing.assert_allclose(seen, expected, rtol=1e-3)
    lmp.close()


@pytest.mark.lammps
def test_context_fields_views_and_props(tmp_path):
    from epd.run import run_deck

    seen = []

    def handler(ctx):
        n = ctx.nlocal
        assert ctx.comm is None
        assert ctx.tag.shape == (n,) and not ctx.tag.flags.writeable
        assert ctx.x_m.shape == (n, 3) and ctx.radius_m.shape == (n,)
        assert ctx.type.dtype == np.int32 and ctx.type.flags.writeable
        np.testing.assert_allclose(ctx.radius_m, 0.42e-6, rtol=1e-12)
        assert 0 < ctx.x_m[:, 0].max() < 12e-6  # SI metres
        # props persist between calls (views into fix property/atom); a second call for the same
        # step (after the driver's rewind at a chunk end) sees the values from before the first
        pre = ctx.props["d_pH"].copy()
        if seen:
            again = seen[-1][0] == ctx.step
            np.testing.assert_array_equal(pre, seen[-1][1] + (0.0 if again else 1.0))
        ctx.props["d_pH"][:] += 1.0
        ctx.q[:] = -1e-3 * ctx.step  # charges are writable and kept
        seen.append((ctx.step, pre, ctx.time_s))

    deck = mini_deck(n=10, n_steps=100, callback_every=20, handlers=[handler], restart_every=0,
                     extra="fix state all property/atom d_pH\n")
    res = run_deck(deck, tmp_path / "r", progress=False, comm=None, chunk_steps=1000)
    steps = [s for s, _, _ in seen]
    # every 20 steps; the first and the last step once more after the driver's rewind at the
    # zero-length first chunk and at the end of the run
    assert steps == [0, 0, 20, 40, 60, 80, 100, 100]
    for s, _, t in seen:
        assert t == pytest.approx(s * 2e-6, rel=1e-12)
    np.testing.assert_allclose(res.final["q"], -0.1, rtol=1e-12)


@pytest.mark.lammps
def test_handler_exception_becomes_one_simulation_error(tmp_path, capfd):
    from epd.run import run_deck

    def handler(ctx):
        if ctx.step == 40:
            raise ValueError("pH model out of range")

    deck = mini_deck(n=10, n_steps=200, callback_every=10, handlers=[handler], restart_every=100)
    with pytest.raises(SimulationError) as err:
        run_deck(deck, tmp_path / "r", progress=False, comm=None, chunk_steps=100)
    msg = str(err.value)
    assert "step 40" in msg and "pH model out of range" in msg and "'mini'" in msg
    assert "\n" not in msg
    assert isinstance(err.value.__cause__, ValueError)
    assert "Exception ignored" not in capfd.readouterr().err
    import json

    meta = json.loads((tmp_path / "r" / "run.json").read_text())
    assert meta["status"] == "failed" and "pH model" in meta["error"]
    # the failure was caught at the end of the first chunk: no restart of the bad chunk
    from epd.run import restart_files

    assert not restart_files(tmp_path / "r")


def test_property_atom_names():
    from epd.callback import property_atom_names

    setup = "fix a all property/atom d_pH d_zeta_V i_bin ghost yes\nfix b all property/atom q\n# fix c all property/atom d_x\n"
    assert property_atom_names(setup) == ["d_pH", "d_zeta_V", "i_bin"]

"""Python in the LAMMPS time loop: the fix-external callback of a run (driver side of the deck/run contract).

(Over 400 lines on purpose: the dispatcher's ghost, rewind and chunk-boundary rules and its ctypes fast
path are one protocol with the run driver; about a third of the file is the documentation of those rules.)

The deck puts ``fix epd_callback all external pf/callback N 1`` in its setup and a
``CallbackSpec(fix_id, every, handlers)`` on the deck. :class:`Dispatcher` registers one
function with ``lmp.set_fix_external_callback``; every N steps LAMMPS calls it at the end of
the force computation (``post_force``), and it

1. zeroes the fix's external-force array (fix external adds it to the forces every step and
   LAMMPS never initialises it; the handlers do not apply forces),
2. snapshots the local ``type``, ``q`` and ``fix property/atom`` values (for the ghost update and
   for :meth:`Dispatcher.rewind`),
3. builds a :class:`CallbackContext` with writable views and calls each handler in order,
4. makes ghost atoms consistent with their owners (see below),
5. catches every exception (ctypes would print and swallow it), records it, and skips the handlers
   from then on; the driver re-raises it after the run returns (:meth:`Dispatcher.raise_if_failed`).

Ghost consistency
-----------------
LAMMPS copies ``type`` and ``q`` to ghost atoms (periodic images and, under MPI, atoms owned by
another rank) only when it rebuilds neighbour lists. A type change made by a handler would reach
the pairs that see the particle through a ghost only at the next rebuild, so a pair crossing the
periodic boundary (or a sub-domain boundary) would keep the old interaction for an unknown number
of steps. After the handlers ran, the dispatcher finds the local atoms whose type or charge
changed, gathers their ``(tag, type[, q])`` over all ranks (under MPI one ``Allgather`` of the
counts and, when anything changed, one ``Allgatherv`` of the packed changes, or one per column when
they exceed 32 kB; nothing in serial)
and writes the new values into every ghost with one of those tags (a ``searchsorted`` on the
sorted changed tags). A change therefore takes effect for every pair from the very next force
computation. Charges go to ghosts only when a pair style reads them (``ghost_charge``; the deck
decides, epd.deck.render.pair_reads_charge): the electrophoretic charge that fix efield uses changes
at every call for every particle inside the growing Nernst layer (in paper_stable 5 % of them at 1 ms,
17 % at 10 ms, 52 % at 0.1 s), while types change only for the particles that cross a state-bin edge
(0-1 a call there). The exchange is
thus proportional to what changed: O(nlocal + nghost) numpy work per callback plus, under MPI, 16
bytes per changed atom on every rank; ``benchmarks/bench_run.py`` and ``bench_callback_mpi.py``
measure it. ``fix property/atom`` values are not copied to ghosts (no pair style reads them; a deck
that needs ghost values of them would add it here).

Chunk boundaries
----------------
Every LAMMPS ``run`` command recomputes the forces at its first step. In one continuous run, the
forces of step s (a callback step) are computed with the types *before* the handlers of step s
ran; the new types act from step s+1. If the driver ends a chunk at such a step and starts the
next ``run`` as is, that recomputation would use the new types one step early, and results would
depend on where chunks end. The driver therefore calls :meth:`Dispatcher.rewind` at such a
boundary: it restores the pre-handler values (and their ghosts); the next ``run`` recomputes the
forces of step s exactly as the continuous run had them and calls the callback again for step s,
so the handlers run again on the same state. Restart files written at a boundary hold that
pre-handler state, so a resumed run continues exactly like a straight one. The one requirement on
handlers: they are functions of the context (step, time, positions, types, charges, properties),
not of how often they were called.
"""

from __future__ import annotations

import ctypes
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import SimulationError
from .lammps_units import length_from_lammps as _length_from_lammps  # the one place of SI <-> LAMMPS units


@dataclass
class CallbackContext:
    """What a handler sees: the local atoms of this rank at ``step``.

    ``type``, ``q`` and the arrays in ``props`` are writable views into LAMMPS memory (local atoms
    only); ``tag``, ``x_m`` and ``radius_m`` are read-only copies in SI. ``q`` is in LAMMPS units
    (picocoulomb) and is None when the atom style has no charge.
    """

    step: int
    time_s: float
    nlocal: int
    tag: np.ndarray
    x_m: np.ndarray
    radius_m: np.ndarray
    type: np.ndarray
    q: np.ndarray | None
    props: dict[str, np.ndarray]
    comm: object | None = None


@dataclass
class CallbackStats:
    """Counters of a dispatcher: calls, time in handlers and in the ghost update (seconds)."""

    calls: int = 0
    handler_s: float = 0.0
    ghost_s: float = 0.0
    total_s: float = 0.0
    ghost_updates: int = 0  # ghost values written

    def as_dict(self) -> dict:
        return {
            "calls": self.calls,
            "handler_s": self.handler_s,
            "ghost_s": self.ghost_s,
            "total_s": self.total_s,
            "ghost_updates": self.ghost_updates,
        }


@dataclass
class _Snapshot:
    step: int
    tag: np.ndarray
    type: np.ndarray
    q: np.ndarray | None
    props: dict[str, np.ndarray] = field(default_factory=dict)


def property_atom_names(setup: str) -> list[str]:
    """Names of the per-atom vectors that ``fix property/atom`` commands in ``setup`` define.

    Only scalar per-atom vectors (``d_name``, ``i_name``) are returned; ``mol``, ``q`` and
    array properties (``d2_name[N]``) are not.
    """
    names: list[str] = []
    for raw in setup.splitlines():
        words = raw.split("#", 1)[0].split()
        if len(words) > 4 and words[0] == "fix" and words[3] == "property/atom":
            for w in words[4:]:
                if w in ("ghost", "yes", "no"):
                    continue
                if (w.startswith("d_") or w.startswith("i_")) and w not in names:
                    names.append(w)
    return names


class Dispatcher:
    """Calls the deck's handlers from the fix-external callback of one LAMMPS instance.

    Parameters
    ----------
    lmp : lammps.lammps
        The instance (setup already executed, so the fix exists).
    fix_id : str
        ID of the ``fix external pf/callback`` (``"epd_callback"`` in decks).
    handlers : sequence of callables ``handler(ctx: CallbackContext) -> None``
    dt_s : float
        Time step in seconds; ``ctx.time_s = step * dt_s``.
    comm : mpi4py communicator or None
    prop_names : names of ``fix property/atom`` vectors passed as ``ctx.props``
    ghost_sync : bool
        Update ghosts after the handlers (see the module docstring). Off only for measurements
        and for the test that shows why it is needed.
    ghost_charge : bool
        Copy changed charges to ghosts too (needed only when a pair style reads ``q``).
    """

    def __init__(
        self,
        lmp,
        fix_id: str,
        handlers: Sequence[Callable[[CallbackContext], None]],
        dt_s: float,
        *,
        comm=None,
        prop_names: Sequence[str] = (),
        ghost_sync: bool = True,
        ghost_charge: bool = True,
    ):
        self.lmp = lmp
        self.fix_id = fix_id
        self.handlers = list(handlers)
        self.dt_s = float(dt_s)
        self.comm = comm
        self.prop_names = list(prop_names)
        self.ghost_sync = ghost_sync
        self.stats = CallbackStats()
        self.error: BaseException | None = None
        self.error_step: int | None = None
        self.error_traceback: str = ""
        self.last_step: int | None = None
        self._snapshot: _Snapshot | None = None
        self._has_q = int(lmp.extract_setting("q_flag")) == 1
        self._ghost_q = self._has_q and bool(ghost_charge)
        self._installed = False
        self._dtypes: dict[str, int] = {}
        self._cache: dict[str, np.ndarray] = {}  # views of LAMMPS per-atom arrays, valid while nmax is
        self._nmax = -1
        self._globals: dict[str, ctypes.c_int] = {}
        self._owner = None  # serial ghost -> owner map (see _ghost_owners)

    # -- installation -------------------------------------------------------------------------

    def install(self) -> None:
        """Register the callback with LAMMPS and zero the external-force array.

        The callback is registered through the C library directly (not ``lmp.set_fix_external_callback``,
        whose wrapper builds three numpy arrays from raw pointers on every call): the dispatcher reads
        the same arrays through its cached views (``_atom``), which costs nothing per call.
        """
        lmp = self.lmp

        def raw(caller, ntimestep, nlocal, tag_ptr, x_ptr, fext_ptr):
            self._callback(caller, ntimestep, nlocal, None, None, None)

        from lammps.core import ExceptionCheck

        cfunc = lmp.FIX_EXTERNAL_CALLBACK_FUNC(raw)
        lmp.callback[self.fix_id] = {"function": cfunc, "caller": None}  # keeps cfunc alive, as lammps does
        with ExceptionCheck(lmp):
            lmp.lib.lammps_set_fix_external_callback(lmp.lmp, self.fix_id.encode(), cfunc, None)
        self._installed = True
        self.zero_external_force()

    def zero_external_force(self) -> None:
        """Zero fix external's force array for the local atoms (LAMMPS leaves it uninitialised)."""
        self._refresh()
        nlocal = int(self.lmp.extract_global("nlocal"))
        if nlocal == 0:
            return
        f = self._fext()
        if f is not None:
            f[:nlocal] = 0.0

    # -- the callback -------------------------------------------------------------------------

    def _callback(self, caller, ntimestep, nlocal, tag, x, fext) -> None:
        # Never let an exception escape into ctypes: it would be printed and lost.
        t0 = time.perf_counter()
        try:
            self._refresh()
            if fext is None:
                fext = self._fext()
            if fext is not None:
                fext[:nlocal] = 0.0
            self.dispatch(int(ntimestep), int(nlocal), tag, x)
        except BaseException as exc:
            self._record(int(ntimestep), exc)
        self.stats.total_s += time.perf_counter() - t0

    def _record(self, step: int, exc: BaseException) -> None:
        if self.error is None:
            self.error = exc
            self.error_step = step
            self.error_traceback = traceback.format_exc()

    def _refresh(self) -> None:
        """Drop the cached views when LAMMPS reallocated its per-atom arrays.

        Per-atom arrays (atom vectors, ``fix property/atom`` values, fix external's force array) are
        (re)allocated together, and only when ``atom->nmax`` changes; sorting and migration move
        values inside them. So the views stay valid while nmax does: one query per call instead
        of one pointer query per array.
        """
        nmax = self._global_int("nmax")
        if nmax != self._nmax:
            self._nmax = nmax
            self._cache.clear()
            self._owner = None

    def _atom(self, name: str, n: int) -> np.ndarray:
        """View of the first ``n`` entries of per-atom vector ``name`` (cached; see :meth:`_refresh`)."""
        view = self._cache.get(name)
        if view is None or len(view) < n:
            dtype = self._dtypes.get(name)
            if dtype is None:
                dtype = self._dtypes[name] = self.lmp.extract_atom_datatype(name)
            size = max(n, self._nmax, 1)
            if name == "x":
                view = self.lmp.numpy.extract_atom(name, dtype=dtype, nelem=size, dim=3)
            else:
                view = self.lmp.numpy.extract_atom(name, dtype=dtype, nelem=size)
            self._cache[name] = view
        return view[:n]

    def _fext(self):
        view = self._cache.get("__fext__")
        if view is None:
            ptr = self.lmp.fix_external_get_force(self.fix_id)
            if not ptr:
                return None
            view = self._cache["__fext__"] = self.lmp.numpy.darray(ptr, max(self._nmax, 1), 3)
        return view

    def _global_int(self, name: str) -> int:
        """An int global of LAMMPS (``nmax``, ``nghost``) read through its address, found once.

        ``lammps_extract_global`` returns the address of the variable itself (a member of the Atom
        class, which lives as long as the instance); ``lmp.extract_global`` costs 3-10 us a call.
        """
        c = self._globals.get(name)
        if c is None:
            fn = self.lmp.lib["lammps_extract_global"]  # a private function object: own restype
            fn.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
            fn.restype = ctypes.c_void_p
            addr = fn(self.lmp.lmp, name.encode())
            if not addr or self.lmp.extract_global_datatype(name) != _LAMMPS_INT:
                return int(self.lmp.extract_global(name, _LAMMPS_INT))
            c = self._globals[name] = ctypes.c_int.from_address(addr)
        return c.value

    def _nghost(self) -> int:
        return self._global_int("nghost")

    def _views(self, nlocal: int):
        nall = nlocal + self._nghost()
        typ = self._atom("type", nall)
        q = self._atom("q", nall) if self._has_q else None
        return nall, typ, q

    def _ghost_charges(self, q):
        """``q`` when ghosts must carry charges, else None (the ghost update then leaves them alone)."""
        return q if self._ghost_q else None

    def dispatch(self, step: int, nlocal: int, tag=None, x=None) -> None:
        """Run the handlers for ``step`` on the current local atoms, then update ghosts.

        Called by LAMMPS through the callback; the driver calls it directly (``tag``/``x`` None)
        to re-apply the handlers after :meth:`rewind` at the end of a run.
        """
        if tag is None:
            self._refresh()
            tag = self._atom("id", nlocal)
            x = self._atom("x", nlocal)
        nall, typ, q = self._views(nlocal)
        typ_local = typ[:nlocal]
        q_local = q[:nlocal] if q is not None else None
        props = {name: self._atom(name, nlocal) for name in self.prop_names}
        snap = _Snapshot(
            step=step,
            tag=tag[:nlocal].copy(),
            type=typ_local.copy(),
            q=q_local.copy() if q_local is not None else None,
            props={k: v.copy() for k, v in props.items()},
        )
        self._snapshot = snap
        self.last_step = step
        t0 = time.perf_counter()
        if self.error is None and self.handlers:
            ctx = CallbackContext(
                step=step,
                time_s=step * self.dt_s,
                nlocal=nlocal,
                tag=snap.tag,
                x_m=_length_from_lammps(x[:nlocal]),
                radius_m=_length_from_lammps(self._atom("radius", nlocal)),
                type=typ_local,
                q=q_local,
                props=props,
                comm=self.comm,
            )
            ctx.tag.flags.writeable = False
            try:
                for handler in self.handlers:
                    handler(ctx)
            except BaseException as exc:
                self._record(step, exc)
        t1 = time.perf_counter()
        self.stats.calls += 1
        self.stats.handler_s += t1 - t0
        if self.ghost_sync:
            gq = self._ghost_charges(q)
            self._update_ghosts(nlocal, nall, snap.tag, snap.type, snap.q if gq is not None else None, typ, gq)
        self.stats.ghost_s += time.perf_counter() - t1

    # -- ghosts -------------------------------------------------------------------------------

    def _ghost_owners(self, nlocal: int, nall: int, tag_local) -> np.ndarray | None:
        """Serial run: the local index of the owner of every ghost (its periodic image), cached.

        The ghost list and the local order change only when LAMMPS rebuilds neighbour lists (and
        sorts atoms); the cache is checked against both tag arrays (two comparisons), and rebuilt
        with one argsort + searchsorted when they differ. None when a ghost has no local owner
        (cannot happen on one rank; the general path then handles it).
        """
        gtag = self._atom("id", nall)[nlocal:nall]
        c = self._owner
        if (c is not None and len(c[0]) == nlocal and len(c[1]) == nall - nlocal and np.array_equal(c[1], gtag)
                and np.array_equal(c[0], tag_local)):
            return c[2]
        order = np.argsort(tag_local, kind="stable")
        pos = np.searchsorted(tag_local[order], gtag)
        pos[pos >= nlocal] = 0
        owner = order[pos] if nlocal else pos
        if nlocal == 0 or not np.array_equal(tag_local[owner], gtag):
            self._owner = None
            return None
        self._owner = (tag_local.copy(), gtag.copy(), owner)
        return owner

    def _update_ghosts(self, nlocal, nall, tag_local, old_type, old_q, typ, q) -> None:
        """Write changed (type, q) of local atoms into all ghosts with the same tag, on every rank."""
        serial = self.comm is None or self.comm.Get_size() == 1
        if serial:
            if nall == nlocal:
                return
            owner = self._ghost_owners(nlocal, nall, tag_local)
            if owner is not None:
                # on one rank every ghost is an image of a local atom: copy the owners' values
                new_t = typ[owner]
                diff = typ[nlocal:nall] != new_t
                if q is not None:
                    new_q = q[owner]
                    diff |= q[nlocal:nall] != new_q
                count = int(np.count_nonzero(diff))
                if count:
                    typ[nlocal:nall] = new_t
                    if q is not None:
                        q[nlocal:nall] = new_q
                    self.stats.ghost_updates += count
                return
        changed = typ[:nlocal] != old_type
        if q is not None:
            changed |= q[:nlocal] != old_q
        idx = np.flatnonzero(changed)
        # one int64 block per changed atom: tag, type (and the bits of q), one collective
        packed = np.empty((len(idx), 2 if q is None else 3), dtype=np.int64)
        packed[:, 0] = tag_local[idx]
        packed[:, 1] = typ[:nlocal][idx]
        if q is not None:
            packed[:, 2] = np.ascontiguousarray(q[:nlocal][idx], dtype=np.float64).view(np.int64)
        packed = self._allgather_changes(packed)
        if len(packed) == 0 or nall == nlocal:
            return
        ctag, ctype = packed[:, 0], packed[:, 1]
        cq = packed[:, 2].view(np.float64) if q is not None else None
        order = np.argsort(ctag, kind="stable")
        stags = ctag[order]
        gtag = self._atom("id", nall)[nlocal:nall].astype(np.int64)
        pos = np.searchsorted(stags, gtag)
        pos[pos >= len(stags)] = 0
        hit = stags[pos] == gtag
        if not hit.any():
            return
        gi = nlocal + np.flatnonzero(hit)
        src = order[pos[hit]]
        typ[gi] = ctype[src]
        if cq is not None:
            q[gi] = cq[src]
        self.stats.ghost_updates += int(hit.sum())

    def _allgather_changes(self, packed: np.ndarray) -> np.ndarray:
        """The rows (changed atoms) of every rank, concatenated in rank order (int64, same columns)."""
        comm = self.comm
        if comm is None or comm.Get_size() == 1:
            return packed
        from mpi4py import MPI

        width = packed.shape[1]
        counts = np.empty(comm.Get_size(), dtype=np.int64)
        comm.Allgather(np.array([len(packed)], dtype=np.int64), counts)  # a buffer collective (no pickling)
        total = int(counts.sum())
        if total == 0:
            return packed[:0]
        displ = np.concatenate([[0], np.cumsum(counts)[:-1]])
        if total * width * 8 <= _PACKED_BYTES:
            out = np.empty((total, width), dtype=np.int64)
            comm.Allgatherv(np.ascontiguousarray(packed), [out, counts * width, displ * width, MPI.INT64_T])
            return out
        # large exchanges column by column: MPICH's Allgatherv of one large message is several times slower
        # than of a few smaller ones here (10,000 changes a rank: 1-2 ms packed, 0.13-0.3 ms by column)
        out = np.empty((width, total), dtype=np.int64)  # one contiguous row per column, returned transposed
        for c in range(width):
            comm.Allgatherv(np.ascontiguousarray(packed[:, c]), [out[c], counts, displ, MPI.INT64_T])
        return out.T

    # -- chunk boundaries ---------------------------------------------------------------------

    def rewind(self, step: int) -> bool:
        """Restore the values the handlers of ``step`` changed (locals and ghosts).

        Returns True when the handlers ran at ``step`` (and were rewound), else False. Must be
        called on every rank (the ghost update is collective under MPI).
        """
        fired = self._snapshot is not None and self._snapshot.step == step
        if self.comm is not None and self.comm.Get_size() > 1:
            fired = bool(self.comm.allreduce(int(fired), op=_mpi_max()))
        if not fired:
            return False
        snap = self._snapshot
        lmp = self.lmp
        self._refresh()
        nlocal = int(lmp.extract_global("nlocal"))
        nall, typ, q = self._views(nlocal)
        if snap is None or len(snap.tag) != nlocal:
            raise RuntimeError("rewind: local atoms changed since the callback")  # cannot happen between runs
        tag_now = self._atom("id", nlocal)
        if not np.array_equal(tag_now, snap.tag):
            raise RuntimeError("rewind: local atoms were reordered since the callback")
        new_type = typ[:nlocal].copy()
        new_q = q[:nlocal].copy() if q is not None else None
        typ[:nlocal] = snap.type
        if q is not None:
            q[:nlocal] = snap.q
        for name, old in snap.props.items():
            self._atom(name, nlocal)[:] = old
        # ghosts: "changed" relative to the values the ghosts now hold (the post-handler ones)
        gq = self._ghost_charges(q)
        self._update_ghosts(nlocal, nall, snap.tag, new_type, new_q if gq is not None else None, typ, gq)
        self._snapshot = None
        return True

    def raise_if_failed(self) -> None:
        """Re-raise a recorded handler exception (collectively under MPI)."""
        failed = self.error is not None
        if self.comm is not None and self.comm.Get_size() > 1:
            failed = bool(self.comm.allreduce(int(failed), op=_mpi_max()))
        if failed:
            if self.error is None:
                raise SimulationError("a callback handler failed on another MPI rank")
            raise CallbackError(self.error_step, self.error, self.error_traceback)


class CallbackError(SimulationError):
    """A handler raised inside the LAMMPS callback; raised by the driver after the run returned."""

    def __init__(self, step: int | None, original: BaseException, tb: str = ""):
        self.step = step
        self.original = original
        self.traceback = tb
        text = " ".join(str(original).split())
        if len(text) > 300:
            text = text[:297] + "..."
        super().__init__(f"callback handler failed at step {step}: {type(original).__name__}: {text}")


_LAMMPS_INT = 0  # lammps.constants.LAMMPS_INT
_PACKED_BYTES = 32768  # up to this size the changes go in one packed Allgatherv, beyond it by column


def _mpi_max():
    from mpi4py import MPI

    return MPI.MAX

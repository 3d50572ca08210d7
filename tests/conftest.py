"""Session set-up of the test suite: the table cache, the two tiers and their guard, the xdist schedule.

The tiers (docs/developer/testing.md): a test that starts LAMMPS carries the ``lammps`` marker, one that
starts a process (the CLI, Snakemake, mpirun, a script) the ``subprocess`` marker. Most tests get them
here, at collection, from what their code (and the fixtures and helpers it uses, in tests/ and in epd)
refers to; the rest are marked by hand. ``make test-fast`` deselects both and ``slow``. The guard makes
the marking true: in every run, an unmarked test that starts LAMMPS or a process fails, naming the marker.
"""

import inspect
import os
import shutil
import tempfile
import types
from pathlib import Path

import pytest

import epd

REPO = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
PACKAGE = Path(epd.__file__).resolve().parent  # also when epd is installed from the wheel

# The table cache (epd.tables, EPD_CACHE_DIR) of a test session lives in a temporary folder that the
# session removes: tests never read tables cached by another version of the code, and the user's
# ~/.cache/epd does not fill up with test tables. Set here, so every subprocess (CLI, Snakemake) inherits it.
# xdist workers inherit it from the controller too (one cache for the session; its writes are atomic),
# and only the process that made it removes it.
_OWN_CACHE = "EPD_CACHE_DIR" not in os.environ
if _OWN_CACHE:
    os.environ["EPD_CACHE_DIR"] = tempfile.mkdtemp(prefix="epd-test-cache-")


def pytest_sessionfinish(session, exitstatus):
    if _OWN_CACHE:
        shutil.rmtree(os.environ["EPD_CACHE_DIR"], ignore_errors=True)


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


# ------------------------------------------------------------------ automatic markers

HEAVY = ("lammps", "subprocess")  # a test with either may start what the guard forbids the others


def _heavy_objects() -> dict[int, str]:
    """id -> marker of the callables and modules that start LAMMPS or a process."""
    import concurrent.futures
    import multiprocessing
    import pty
    import subprocess

    import epd.lammps_runtime as rt
    out = {id(rt.new_lammps): "lammps", id(rt.lammps_module): "lammps"}
    for obj in (subprocess, multiprocessing, pty, concurrent.futures.ProcessPoolExecutor, multiprocessing.Pool,
                multiprocessing.Process, multiprocessing.get_context):
        out[id(obj)] = "subprocess"
    for name in ("system", "fork", "forkpty", "posix_spawn", "posix_spawnp", "execv", "execvp", "spawnv"):
        if hasattr(os, name):
            out[id(getattr(os, name))] = "subprocess"
    return out


_LOCAL_IMPORTS = {"subprocess": "subprocess", "multiprocessing": "subprocess", "lammps_runtime": "lammps",
                  "new_lammps": "lammps"}


def _ours(obj) -> bool:
    """A function or class of the tests or of the epd package (followed into), not of a library."""
    if not (inspect.isfunction(obj) or inspect.isclass(obj)):
        return False
    try:
        f = inspect.getsourcefile(obj)
    except (TypeError, OSError):
        return False
    return f is not None and (f.startswith(str(TESTS)) or f.startswith(str(PACKAGE)))


def _codes(code: types.CodeType):
    yield code
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            yield from _codes(c)


class _Scanner:
    """What an object's code may start, by the names it refers to, followed through our own functions,
    classes (all their methods: an object of ours that is used may have any of them called) and modules (the
    attributes named). Names only: a call the scanner cannot resolve (a value from a dict, an argument, a
    method of an object passed in; inside a call cycle, the part found after the cycle closes) is missed,
    and the guard then asks for a marker by hand."""

    def __init__(self):
        self.heavy = _heavy_objects()
        self.memo: dict[int, frozenset[str]] = {}

    def of(self, obj) -> frozenset[str]:
        obj = inspect.unwrap(obj) if callable(obj) else obj
        key = id(obj)
        if key in self.memo:
            return self.memo[key]
        self.memo[key] = frozenset()  # a cycle adds nothing
        found: set[str] = set()
        if inspect.isfunction(obj):
            names = {n for c in _codes(obj.__code__) for n in c.co_names}
            for n in names:
                target = obj.__globals__.get(n)
                if target is None:  # a local import (import subprocess inside the function)
                    found |= {_LOCAL_IMPORTS[n]} if n in _LOCAL_IMPORTS else set()
                    continue
                found |= self._target(target, names)
            owner = obj.__globals__.get(obj.__qualname__.split(".")[0]) if "." in obj.__qualname__ else None
            if inspect.isclass(owner):  # a method: the other methods it calls on self
                for klass in owner.__mro__:
                    for n in names:
                        member = vars(klass).get(n)
                        if inspect.isfunction(member) and member is not obj and _ours(member):
                            found |= self.of(member)
        self.memo[key] = frozenset(found)
        return self.memo[key]

    def _target(self, target, names) -> set[str]:
        if id(target) in self.heavy:
            return {self.heavy[id(target)]}
        if isinstance(target, types.ModuleType):
            where = getattr(target, "__file__", None) or ""
            if not (target is os or where.startswith(str(TESTS)) or where.startswith(str(PACKAGE))):
                return set()
            found: set[str] = set()
            for attr in names:
                sub = getattr(target, attr, None)
                if sub is not None and not isinstance(sub, types.ModuleType | int | float | str):
                    if id(sub) in self.heavy:
                        found.add(self.heavy[id(sub)])
                    elif _ours(sub):
                        found |= self.of(sub)
            return found
        if not _ours(target):
            return set()
        if inspect.isclass(target):  # an object of ours, used: any of its methods may be called on it
            found = set()
            for klass in target.__mro__:
                for member in vars(klass).values():
                    member = getattr(member, "__func__", getattr(member, "fget", member))
                    if inspect.isfunction(member) and _ours(member):
                        found |= self.of(member)
            return found
        return set(self.of(target))


@pytest.hookimpl(tryfirst=True)  # before -m deselects by these markers
def pytest_collection_modifyitems(session, config, items):
    scanner = _Scanner()
    for item in items:
        own = {m.name for m in item.iter_markers()}
        if "mpi" in own:  # mpirun is a process
            own.add("subprocess")
        if not (own & set(HEAVY)) and isinstance(item, pytest.Function):
            found = set(scanner.of(item.function))
            for defs in item._fixtureinfo.name2fixturedefs.values():
                for fd in defs:
                    if _ours(fd.func):
                        found |= scanner.of(fd.func)
            own |= found
        for name in sorted(own & set(HEAVY)):
            if not item.get_closest_marker(name):
                item.add_marker(name)
        _group(item)
    _long_first(items)


# ------------------------------------------------------------------ xdist: groups and order

def _group(item) -> None:
    """Under xdist, tests sharing a module-scoped fixture of their module run on one worker, so the fixture
    (a Snakemake pipeline, a Slurm cluster, a LAMMPS run) is made once, as in a serial run."""
    if item.get_closest_marker("xdist_group") or not isinstance(item, pytest.Function):
        return
    for defs in item._fixtureinfo.name2fixturedefs.values():
        if any(fd.scope in ("module", "package", "class") and _ours(fd.func) for fd in defs):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
            return


def _weight(item) -> int:
    return 2 if item.get_closest_marker("slow") else 1 if any(item.get_closest_marker(m) for m in HEAVY) else 0


def _long_first(items) -> None:
    """Modules with slow tests first, then those that start LAMMPS or processes, then the rest, each
    module's tests kept together and in their order: two workers end together instead of one waiting
    on the last long test. (A stable sort: within a weight, the collection order.)"""
    modules: dict[str, int] = {}
    for it in items:
        key = it.nodeid.split("::")[0]
        modules[key] = max(modules.get(key, 0), _weight(it))
    order = {k: i for i, k in enumerate(modules)}
    items.sort(key=lambda it: (-modules[it.nodeid.split("::")[0]], order[it.nodeid.split("::")[0]]))


# ------------------------------------------------------------------ the guard

class TierViolation(RuntimeError):
    pass


_active: dict[str, object] = {"item": None}


def _violation(what: str, marker: str):
    item = _active["item"]
    if item is None:
        return
    msg = (f"{item.nodeid} {what} but has no @pytest.mark.{marker}: mark it (or use what the automatic "
           f"marking sees, docs/developer/testing.md), so that make test-fast leaves it out")
    item.stash.setdefault(_VIOLATIONS, []).append(msg)
    raise TierViolation(msg)


_VIOLATIONS = pytest.StashKey[list]()


def _wrap(owner, name: str, what: str, marker: str) -> None:
    orig = getattr(owner, name, None)
    if orig is None:
        return

    def guarded(*args, **kwargs):
        _violation(what, marker)
        return orig(*args, **kwargs)

    guarded.__wrapped__ = orig  # type: ignore[attr-defined]
    setattr(owner, name, guarded)


def _install_guard() -> None:
    import _posixsubprocess
    import subprocess

    _wrap(subprocess.Popen, "__init__", "starts a process (subprocess.Popen)", "subprocess")
    _wrap(_posixsubprocess, "fork_exec", "starts a process (fork_exec)", "subprocess")
    for name in ("system", "fork", "forkpty", "posix_spawn", "posix_spawnp"):
        _wrap(os, name, f"starts a process (os.{name})", "subprocess")
    try:
        from epd.lammps_runtime import lammps_module
        cls = lammps_module().lammps
    except Exception:  # no LAMMPS here: nothing to guard, and the lammps tests fail on their own
        return

    def refused_new(klass, *args, **kwargs):
        # in __new__, not __init__: a refused instance never exists, so its __del__ does not complain
        _violation("starts LAMMPS (lammps.lammps)", "lammps")
        return object.__new__(klass)

    cls.__new__ = refused_new


def pytest_configure(config):
    _install_guard()


def _guarded(item) -> bool:
    return not any(item.get_closest_marker(m) for m in HEAVY)


def _guard_phase(item):
    """The body of the set-up and call wrappers: the guard watches ``item`` while the phase runs."""
    _active["item"] = item if _guarded(item) else None
    try:
        return (yield)
    finally:
        _active["item"] = None


@pytest.hookimpl(wrapper=True)
def pytest_runtest_setup(item):
    return (yield from _guard_phase(item))


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    return (yield from _guard_phase(item))


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    report = yield
    found = item.stash.get(_VIOLATIONS, None)
    if found and call.when in ("setup", "call"):
        # failed even when the test (or the code under it) caught the guard's exception
        report.outcome = "failed"
        report.longrepr = "\n".join(dict.fromkeys(found))
    return report

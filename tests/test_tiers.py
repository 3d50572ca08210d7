"""The fast tier's guard and the automatic markers (tests/conftest.py, docs/developer/testing.md)."""

import subprocess
import sys
import textwrap
from pathlib import Path

import conftest
import pytest
from lammps_helpers import setup_lammps

from epd.lammps_runtime import new_lammps


def _pure(x):
    return sorted(x)


def _through_a_helper(folder):
    return setup_lammps(None, folder, None)


def _runs_a_script():
    return subprocess.run([sys.executable, "-c", "pass"], check=True)


# reached through a dict, which the scanner does not look into: the test below stays unmarked, guard on
_STARTERS = {"lammps": new_lammps, "process": subprocess.Popen}


def test_the_scanner_sees_lammps_and_processes_through_helpers_and_not_in_pure_code():
    scan = conftest._Scanner()
    assert scan.of(_pure) == frozenset()
    assert scan.of(_through_a_helper) == {"lammps"}  # tests/lammps_helpers -> epd.lammps_runtime.new_lammps
    assert scan.of(_runs_a_script) == {"subprocess"}
    # into the package: the run of a deck starts LAMMPS, the scene loader does not
    from epd.run import run_deck
    from epd.scene import load_scene
    assert "lammps" in scan.of(run_deck) and scan.of(load_scene) == frozenset()


def test_an_unmarked_test_that_starts_lammps_or_a_process_is_refused(request):
    # this test is unmarked: the guard is on for it. What it records would fail it; cleared once checked.
    with pytest.raises(conftest.TierViolation, match=r"starts LAMMPS .* no @pytest.mark.lammps"):
        _STARTERS["lammps"]()
    with pytest.raises(conftest.TierViolation, match=r"starts a process .* no @pytest.mark.subprocess"):
        _STARTERS["process"](["true"])
    found = request.node.stash[conftest._VIOLATIONS]
    assert len(found) == 2 and all(request.node.nodeid in m for m in found)
    found.clear()


INNER = """
import subprocess
import pytest
from epd.lammps_runtime import new_lammps

HIDDEN = {"lammps": new_lammps, "process": subprocess.Popen}  # out of the scanner's sight

def test_hidden_lammps_swallowed():
    try:
        HIDDEN["lammps"]()
    except Exception:
        pass  # the guard's record fails it all the same

def test_hidden_process():
    HIDDEN["process"](["true"]).wait()

@pytest.mark.subprocess
def test_hidden_process_marked():
    HIDDEN["process"](["true"]).wait()

def test_visible_process():
    subprocess.run(["true"], check=True)  # marked subprocess at collection

def test_pure():
    assert sum([1, 2]) == 3
"""


def test_the_guard_fails_unmarked_tests_in_a_real_session(tmp_path):
    """A pytest session with this conftest: the unmarked tests that start LAMMPS (even catching the refusal)
    or a process where the scanner cannot see it fail, naming the marker to add; the marked one, the one the
    scanner marks and the pure one pass; the fast selection leaves out the two marked ones."""
    (tmp_path / "conftest.py").write_text(Path(conftest.__file__).read_text())
    (tmp_path / "test_inner.py").write_text(textwrap.dedent(INNER))
    args = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", "-W", "ignore::pytest.PytestUnknownMarkWarning",
            "--rootdir", str(tmp_path), "-c", str(tmp_path / "none.ini"), str(tmp_path)]
    (tmp_path / "none.ini").write_text("[pytest]\n")
    res = subprocess.run(args, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    out = res.stdout + res.stderr
    assert res.returncode == 1, out
    assert "2 failed, 3 passed" in out, out
    assert "test_hidden_lammps_swallowed starts LAMMPS (lammps.lammps) but has no @pytest.mark.lammps" in out
    assert "test_hidden_process starts a process (subprocess.Popen) but has no @pytest.mark.subprocess" in out
    fast = subprocess.run(args + ["-m", "not (lammps or subprocess)"], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path)
    assert fast.returncode == 1 and "2 failed, 1 passed, 2 deselected" in fast.stdout, fast.stdout + fast.stderr

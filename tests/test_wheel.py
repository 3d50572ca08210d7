"""The built wheel, installed (not editable) into a fresh virtual environment, runs ``epd demo``: the package
finds its data (the default zeta curve, the scenes, the schema, the report template) through itself."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

pytestmark = [pytest.mark.slow, pytest.mark.lammps, pytest.mark.subprocess]


def _run(cmd, **kw):  # the timeout only bounds a hang: the demo takes about a minute on an idle machine
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=2400, **kw)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))}:\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return res


def test_the_built_wheel_in_a_fresh_venv_runs_the_demo(tmp_path):
    # build from a copy of the sources: the build writes build/ and *.egg-info beside them
    src = tmp_path / "src"
    shutil.copytree(REPO / "workflow" / "epd", src / "workflow" / "epd",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, src / name)
    wheels = tmp_path / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation", "--no-index",
          "-w", str(wheels), str(src)])
    (wheel,) = wheels.glob("epd-*.whl")

    # a fresh venv whose dependencies come from this one (a .pth line: a plain path, so this venv's
    # editable epd, a .pth finder there, is not loaded) and whose epd is the wheel's
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)])
    site = next((venv / "lib").glob("python3.*/site-packages"))
    deps = next(Path(p) for p in sys.path if p.endswith("site-packages") and Path(p).is_relative_to(sys.prefix))
    (site / "zz_deps_of_the_test_venv.pth").write_text(f"{deps}\n")
    # the mpich wheel's libraries live in <prefix>/lib (libmpi, and mpich/ beside it on its $ORIGIN runpath),
    # where epd.lammps_runtime looks for libmpi: linked from this venv's, as the dependencies are
    for lib in (Path(sys.prefix) / "lib").iterdir():
        if lib.name.startswith("lib") or lib.name == "mpich":
            (venv / "lib" / lib.name).symlink_to(lib)
    _run([sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"), "install", "--quiet", "--no-deps",
          "--no-index", str(wheel)])

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    py = venv / "bin" / "python"
    code = ("import epd, epd.physics.zeta as z, epd.report.build as b\n"
            "assert b.TEMPLATE.read_text().startswith('#') and z.ZetaCurve.default().iep_pH is not None\n"
            "print(epd.__file__, z.DEFAULT_ZETA_CSV, b.TEMPLATE)")
    where = _run([str(py), "-c", code], env=env, cwd=tmp_path).stdout.split()
    assert len(where) == 3 and all(Path(p).is_relative_to(site / "epd") for p in where), where  # the wheel's

    out = tmp_path / "demo"
    res = _run([str(venv / "bin" / "epd"), "demo", "-o", str(out), "--no-progress"], env=env, cwd=tmp_path)
    text = res.stdout + res.stderr
    phi = re.search(r"deposit packing density ([0-9.]+) \(area fraction of its band, (\d+) particles\)", text)
    state = re.search(r"suspension ahead of the deposit: (\w+)", text)
    # as tests/analysis/test_demo.py: a dense deposit of a stable suspension
    assert phi and 0.6 < float(phi.group(1)) < 0.91 and int(phi.group(2)) >= 20, text[-3000:]
    assert state and state.group(1) == "stable"
    assert "LAMMPS warning" not in text
    assert not [ln for ln in (out / "run" / "log.lammps").read_text().splitlines() if ln.startswith("WARNING")]

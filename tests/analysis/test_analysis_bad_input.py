"""Bad input to ``epd analyze`` and ``epd figure`` (issue 8's catalogue for these commands): each case
gives exit code 2, one line on stderr naming the cause, and changes no file that existed before."""

import json
import sys

import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, hex_deposit, write_run_json

from epd.cli import main


def _tree(root):
    return {p: (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


@pytest.fixture
def files(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    write_run_json(run, dt_s=1e-5)
    p, lx = hex_deposit(10, 6)
    dump_2d(run / "dump.lammpstrj", [(0, p, A, None), (10, p, A, None)], lx, 30 * A)
    (tmp_path / "empty.dump").write_bytes(b"")
    (tmp_path / "binary.dump").write_bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    (tmp_path / "scene.yaml").write_text("name: x\nparticles: {count: 10}\n")
    text = (run / "dump.lammpstrj").read_text().splitlines()
    k = text.index("ITEM: ATOMS id type x y z radius") + 3
    parts = text[k].split()
    parts[2] = "nan"
    text[k] = " ".join(parts)
    (tmp_path / "nan.dump").write_text("\n".join(text) + "\n")
    (tmp_path / "results.txt").write_text("earlier results\n")
    (tmp_path / "taken.png").mkdir()
    return tmp_path


DUMP = "run/dump.lammpstrj"
CASES = [
    # (argv with {t} = the tmp folder, text the one line must contain)
    (["analyze", "{t}/empty.dump"], "empty file"),
    (["analyze", "{t}/binary.dump"], "a LAMMPS text dump"),
    (["analyze", "{t}/scene.yaml"], "ITEM: TIMESTEP"),
    (["analyze", "{t}/nan.dump"], "non-finite coordinates"),
    (["analyze", f"{{t}}/{DUMP}", "--step", "0"], "--step: 0 is not allowed"),
    (["analyze", f"{{t}}/{DUMP}", "--start", "3", "--stop", "1"], "--start: 3 is not allowed; <= --stop"),
    (["analyze", f"{{t}}/{DUMP}", "--start", "5"], "a range with frames"),
    (["analyze", f"{{t}}/{DUMP}", "-o", "{t}/results.txt"], "a folder (it is a file)"),
    (["analyze", f"{{t}}/{DUMP}", "-o", "/dev/null"], "a folder (it is not a folder)"),
    (["analyze", f"{{t}}/{DUMP}", "-o", "{t}/results.txt/sub"], "is not a folder"),
    (["analyze", f"{{t}}/{DUMP}", "-o", "/proc/epd_analysis_out"], "a folder that can be created"),
    (["figure", "snapshot", f"{{t}}/{DUMP}", "-o", "/dev/null"], "a file name ending in .png or .pdf"),
    (["figure", "snapshot", f"{{t}}/{DUMP}", "-o", "{t}/results.txt/fig.png"], "is a file"),
    (["figure", "snapshot", f"{{t}}/{DUMP}", "-o", "{t}/taken.png"], "a file path (it is a folder"),
    (["figure", "timeseries", f"{{t}}/{DUMP}", "-o", "/proc/epd_fig/ts.png"], "output"),
    (["figure", "timeseries", "{t}/empty.dump", "-o", "{t}/ts.png"], "empty file"),
    (["figure", "snapshot", "{t}/binary.dump", "-o", "{t}/s.png"], "a LAMMPS text dump"),
    (["figure", "profiles", "{t}/nan.dump", "-o", "{t}/p.png"], "non-finite coordinates"),
    (["figure", "animation", f"{{t}}/{DUMP}", "-o", "{t}/a.png"], "a file name ending in .gif"),
]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc stands for a file system that refuses writes")
@pytest.mark.parametrize(("argv", "cause"), CASES, ids=[f"{c[0][0]}-{k}" for k, c in enumerate(CASES)])
def test_bad_input_one_line_exit_2_nothing_changed(files, capsys, argv, cause):
    before = _tree(files)
    code = main([a.replace("{t}", str(files)) for a in argv])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith(f"epd {argv[0]}: error: ") and cause in lines[0], lines[0]
    assert len(lines[0]) < 400 and "Traceback" not in err
    assert _tree(files) == before  # no file changed, none added


def test_good_input_still_works(files, capsys):
    """The same fixture with good arguments: exit 0 (the refusals above are not refusals of everything)."""
    out = files / "out"
    assert main(["analyze", str(files / DUMP), "--json", "-o", str(out), "--start", "1", "--step", "1"]) == 0
    assert len(json.loads(capsys.readouterr().out)["frames"]) == 1 and (out / "frames.csv").is_file()
    assert main(["figure", "snapshot", str(files / DUMP), "-o", str(files / "fig.png")]) == 0

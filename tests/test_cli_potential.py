"""`epd potential` answers with the landscape keys; bad options fail clearly."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from epd.cli import main

EPD = Path(sys.executable).parent / "epd"


def _json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_keys_and_stable_values(capsys):
    out = _json(capsys, "potential", "--radius-nm", "420", "--zeta-mV", "35", "--debye-nm", "38", "--json")
    for key in ("barrier_kT", "barrier_h_nm", "secondary_minimum_kT", "secondary_minimum_h_nm", "energy_at_h_min_kT"):
        assert key in out
    assert out["barrier_kT"] == pytest.approx(360, rel=0.1)
    assert 1.0 < out["barrier_h_nm"] < 20.0
    assert out["regime"] == "stable"


def test_ionic_strength_and_unequal_radii(capsys):
    # 1 mM 1:1 salt -> 1/kappa = 9.6 nm: a flocculating secondary minimum
    out = _json(capsys, "potential", "--ionic-strength-mM", "1", "--radius2-nm", "200", "--json")
    assert out["debye_nm"] == pytest.approx(9.6, rel=0.01)
    assert out["radius_nm"] == pytest.approx([420.0, 200.0])
    assert out["secondary_minimum_kT"] < 0


def test_coagulated_has_null_barrier_or_negative(capsys):
    out = _json(capsys, "potential", "--debye-nm", "2.7", "--json")
    assert out["barrier_kT"] is None or out["barrier_kT"] <= 0
    assert out["regime"] == "coagulated"


def test_console_script_and_plot(tmp_path):
    png = tmp_path / "v.png"
    res = subprocess.run([str(EPD), "potential", "--debye-nm", "10", "--json", "--plot", str(png)],
                         capture_output=True, text=True, check=True)
    out = json.loads(res.stdout)
    assert -10 <= out["secondary_minimum_kT"] <= -1
    assert png.stat().st_size > 20_000


@pytest.mark.parametrize("argv, field", [
    (["--zeta-mV", "500"], "--zeta-mV"),
    (["--radius-nm", "-1"], "--radius-nm"),
    (["--debye-nm", "0"], "--debye-nm"),
    (["--h-min-nm", "0"], "--h-min-nm"),
])
def test_bad_options_name_field_value_range(capsys, argv, field):
    assert main(["potential", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err and "not allowed" in err

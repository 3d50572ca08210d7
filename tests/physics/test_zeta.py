import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from epd.errors import InputError
from epd.physics.zeta import ZetaCurve


def test_default_curve_matches_paper_fig1_description():
    z = ZetaCurve.default()
    assert z.iep_pH == pytest.approx(6.3, abs=1e-9)
    assert z(4.0) == pytest.approx(0.035, abs=1e-12)  # Table I
    assert np.all((z(np.linspace(2, 5, 20)) >= 0.030 - 1e-12) & (z(np.linspace(2, 5, 20)) <= 0.036 + 1e-12))
    assert z(8.0) == pytest.approx(-0.012, abs=1e-12)


def test_monotone_interpolation_and_constant_extrapolation():
    z = ZetaCurve.default()
    ph = np.linspace(0, 14, 2001)
    vals = z(ph)
    assert np.all(np.diff(vals) <= 1e-15)  # no overshoot: the data decrease monotonically
    assert vals[0] == z.zeta_V[0] and vals[-1] == z.zeta_V[-1]


def test_user_csv(tmp_path):
    p = tmp_path / "my.csv"
    p.write_text("# mine\npH,zeta_mV\n3,50\n9,-50\n")
    z = ZetaCurve.from_csv(p)
    assert z.iep_pH == pytest.approx(6.0, abs=1e-9)
    assert z(1.0) == pytest.approx(0.05)


@pytest.mark.parametrize("text, field", [
    ("pH,zeta\n3,50\n9,-50\n", "header"),
    ("pH,zeta_mV\n3,50\n2,-50\n", "zeta_curve.pH"),
    ("pH,zeta_mV\n3,500\n9,-50\n", "line 2: zeta_mV: 500.0 is not allowed"),
    ("pH,zeta_mV\n3,abc\n9,-50\n", "line 2: '3,abc' is not allowed; two numbers"),
    ("pH,zeta_mV\n3,50\n9,-50,1\n", "line 3: '9,-50,1' is not allowed; two numbers"),
    ("# c\n\npH,zeta_mV\n3,50\ninf,-50\n", "line 5: pH: inf is not allowed; a finite pH from 0 to 14"),
    ("pH,zeta_mV\n1e300,50\n9,-50\n", "line 2: pH: 1e"),
    ("pH,zeta_mV\n-1e300,50\n9,-50\n", "line 2: pH: -1e"),
    ("pH,zeta_mV\n3,50\nnan,-50\n", "line 3: pH: nan"),
    ("pH,zeta_mV\n3,-1e300\n9,-50\n", "line 2: zeta_mV"),
    ("# only a comment\n", "header"),
])
def test_bad_csv_names_the_problem(tmp_path, text, field):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy warning on the way: the row is refused first
        with pytest.raises(InputError, match=re.escape(field)) as err:
            ZetaCurve.from_csv(p)
    assert str(p) in str(err.value) and "\n" not in str(err.value)


def test_missing_file():
    with pytest.raises(InputError, match="zeta_curve"):
        ZetaCurve.from_csv("/nonexistent.csv")


def test_the_default_curve_is_package_data_and_the_same_as_potentials(repo_root):
    """epd reads its default curve from the package (an installed wheel has it); potentials/ keeps the same
    file for readers of the repository."""
    import epd
    from epd.physics.zeta import DEFAULT_ZETA_CSV
    packaged = Path(str(DEFAULT_ZETA_CSV))
    assert packaged.is_relative_to(Path(epd.__file__).parent)
    assert packaged.read_bytes() == (repo_root / "potentials" / "zeta_ZrO2_paper_fig1.csv").read_bytes()
    assert ZetaCurve.default().source == str(packaged)

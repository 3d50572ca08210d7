"""Tables cached by content (epd.tables.TableCache): a second build is served from the cache byte for byte,
a changed parameter misses it, concurrent writers leave whole entries; the column formatter writes the bytes
of per-value ``%.17g`` / ``%.16g`` formatting."""

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from lammps_helpers import deck_from, scene_dict

from epd.tables import CACHE_ENV, TableSegment, default_table_cache, segment_rows

COAG = scene_dict("paper_coagulated")


def _tables(deck):
    return {k: v for k, v in deck.files.items() if k.endswith(".table")}


def test_second_build_is_served_from_the_cache_byte_identical(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, "off")
    reference = deck_from("paper_coagulated")
    assert reference._model.table_cache is None
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    first = deck_from("paper_coagulated")
    c1 = first._model.table_cache
    assert c1.folder == tmp_path / "tables" and c1.hits == 0 and c1.misses >= 1
    entries = sorted(p.name for p in (tmp_path / "tables").rglob("*") if p.is_file())
    assert len(entries) == 1 + first.table_report["n_tables"]  # the N search + one entry per table
    second = deck_from("paper_coagulated")
    c2 = second._model.table_cache
    assert c2.misses == 0 and c2.hits == 1 + second.table_report["n_tables"]
    assert _tables(second) == _tables(first) == _tables(reference)
    assert second.text() == first.text() == reference.text()
    # what LAMMPS gets from a cached table: the same numbers
    for t_new, t_ref in zip(second._model.tables, reference._model.tables, strict=True):
        for s_new, s_ref in zip(t_new.segments, t_ref.segments, strict=True):
            np.testing.assert_array_equal(s_new.force, s_ref.force)
            np.testing.assert_array_equal(s_new.energy, s_ref.energy)


def test_a_changed_parameter_misses_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    deck_from("paper_coagulated")
    changed = deck_from("paper_coagulated", particles={**COAG["particles"], "hamaker_J": 1.001e-20})
    c = changed._model.table_cache
    assert c.hits == 0 and c.misses == 1 + changed.table_report["n_tables"]  # the N search and every table
    again = deck_from("paper_coagulated", particles={**COAG["particles"], "hamaker_J": 1.001e-20})
    assert again._model.table_cache.misses == 0 and _tables(again) == _tables(changed)


def test_an_unreadable_entry_is_a_miss_and_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    first = deck_from("paper_coagulated")
    for p in (tmp_path / "tables").rglob("*.npz"):
        p.write_bytes(b"truncated")
    second = deck_from("paper_coagulated")
    assert second._model.table_cache.misses == second.table_report["n_tables"]
    assert _tables(second) == _tables(first)


def test_cache_folder_default_and_off(tmp_path, monkeypatch):
    monkeypatch.delenv(CACHE_ENV, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert default_table_cache().folder == tmp_path / ".cache" / "epd" / "tables"
    for off in ("off", "none", ""):
        monkeypatch.setenv(CACHE_ENV, off)
        assert default_table_cache() is None


def _build_in(folder: str) -> dict:
    import os

    os.environ[CACHE_ENV] = folder
    return _tables(deck_from("paper_coagulated"))


def test_concurrent_writers_leave_whole_entries(tmp_path):
    with ProcessPoolExecutor(2) as pool:
        outs = list(pool.map(_build_in, [str(tmp_path)] * 4))
    assert all(o == outs[0] for o in outs)
    assert not [p for p in (tmp_path / "tables").rglob(".tmp-*")]  # every temporary file was renamed into place
    assert _build_in(str(tmp_path)) == outs[0]


@pytest.mark.parametrize("spacing, fmt", [("rsq", "{:.17g}"), ("r", "{:.16g}")])
def test_column_formatter_writes_the_per_value_bytes(spacing, fmt):
    rng = np.random.default_rng(7)
    n = 5000
    e = rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n)
    f = rng.standard_normal(n) * 10.0 ** rng.integers(-20, 20, n)
    e[:6] = [0.0, -0.0, 5e-324, 1.7976931348623157e308, 0.1, -1 / 3]
    seg = TableSegment(0.5, 2.0, n, e, f, spacing)
    expected = "".join(f"{i + 1} {fmt.format(r)} {fmt.format(a)} {fmt.format(b)}\n"
                       for i, (r, a, b) in enumerate(zip(seg.r, e, f, strict=True)))
    assert segment_rows(seg) == expected

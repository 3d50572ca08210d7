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


def _entry_key(i):
    return f"{i:064x}"


def test_cache_cap_evicts_the_least_recently_used_on_write(tmp_path):
    import os
    import time

    from epd.tables import TableCache

    cache = TableCache(tmp_path, max_bytes=10_000)
    blob = {"x": "y" * 1000}  # ~1 kB per entry
    for i in range(8):
        cache.put_json(_entry_key(i), blob)
        p = cache._path(_entry_key(i), "json")
        os.utime(p, (time.time() - 100 + i, time.time() - 100 + i))  # written in order, a second apart
    assert len(cache.entries()) == 8 and cache.evicted == 0
    assert cache.get_json(_entry_key(0)) == blob  # a hit makes the oldest the most recently used
    for i in range(8, 12):  # 12 kB > 10 kB: evict down to 9 kB
        cache.put_json(_entry_key(i), blob)
    names = {p.stem for p, _, _ in cache.entries()}
    size = sum(b for _, b, _ in cache.entries())
    assert size <= 10_000 and cache.evicted >= 3
    assert _entry_key(0) in names and _entry_key(11) in names  # used recently / just written
    assert _entry_key(1) not in names and _entry_key(2) not in names  # the least recently used went first
    # a cap of 0 keeps only the entry just written
    zero = TableCache(tmp_path, max_bytes=0)
    zero.put_json(_entry_key(99), blob)
    assert [p.stem for p, _, _ in zero.entries()] == [_entry_key(99)]


def test_deck_builds_under_a_small_cap_stay_under_it_and_stay_byte_identical(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, "off")
    reference = deck_from("paper_coagulated")
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    monkeypatch.setenv("EPD_CACHE_MAX_MB", "0.05")  # 52 kB: less than one deck's tables
    first = deck_from("paper_coagulated")
    c = first._model.table_cache
    assert c.max_bytes == int(0.05 * 2**20) and c.evicted >= 1
    assert sum(b for _, b, _ in c.entries()) <= c.max_bytes + max(b for _, b, _ in c.entries())
    assert _tables(first) == _tables(reference) and first.text() == reference.text()
    second = deck_from("paper_coagulated")  # partly evicted: rebuilt where missing, the same bytes
    assert _tables(second) == _tables(reference)


def test_epd_cache_info_and_clear_through_the_cli(tmp_path):
    import os
    import subprocess
    import sys

    env = {**os.environ, CACHE_ENV: str(tmp_path), "EPD_CACHE_MAX_MB": "500"}

    def epd(*args, **extra):
        return subprocess.run([sys.executable, "-m", "epd.cli", *args], capture_output=True, text=True,
                              env={**env, **extra})

    assert epd("deck", "two_particles", "-o", str(tmp_path / "deck")).returncode == 0
    tables = tmp_path / "tables"
    n = len([p for p in tables.rglob("*") if p.is_file()])
    mb = sum(p.stat().st_size for p in tables.rglob("*") if p.is_file()) / 2**20
    assert n >= 2
    foreign = tables / "notes.txt"  # not an entry: clear must leave it
    foreign.write_text("mine")
    out = epd("cache", "info")
    assert out.returncode == 0
    assert out.stdout.splitlines() == [f"folder: {tables}",
                                       f"entries: {n}, {mb:.1f} MB of 500 MB (EPD_CACHE_MAX_MB; least recently used "
                                       "evicted on write)"]
    out = epd("cache", "clear")
    assert out.returncode == 0 and out.stdout.strip() == f"{tables}: removed {n} entries, {mb:.1f} MB"
    assert [p for p in tables.rglob("*") if p.is_file()] == [foreign]
    assert "entries: 0, 0.0 MB" in epd("cache", "info").stdout
    bad = epd("cache", "info", EPD_CACHE_MAX_MB="-3")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "EPD_CACHE_MAX_MB" in bad.stderr
    assert epd("cache", "info", **{CACHE_ENV: "off"}).stdout.startswith("table cache off")

"""Tables cached by content (epd.table_cache.TableCache): a second build is served from the cache byte for byte,
a changed parameter misses it, concurrent writers leave whole entries, a damaged entry is named and rebuilt,
``cache clear`` deletes exactly the entries; the column formatter writes the bytes of per-value ``%.17g`` /
``%.16g`` formatting."""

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
    sub = next(p for p in tables.iterdir() if p.is_dir())
    writing = sub / ".tmp-abc.npz"  # another writer's entry in progress: not clear's to delete
    writing.write_bytes(b"half")
    lookalike = sub / f"{'e' * 64}.json"  # named like an entry, not written by epd
    lookalike.write_text("{}")
    out = epd("cache", "clear")
    assert out.returncode == 0 and out.stdout.strip() == f"{tables}: removed {n} entries, {mb:.1f} MB"
    assert sorted(p for p in tables.rglob("*") if p.is_file()) == sorted([foreign, writing, lookalike])
    for p in (writing, lookalike):
        p.unlink()
    assert "entries: 0, 0.0 MB" in epd("cache", "info").stdout
    bad = epd("cache", "info", EPD_CACHE_MAX_MB="-3")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "EPD_CACHE_MAX_MB" in bad.stderr
    assert epd("cache", "info", **{CACHE_ENV: "off"}).stdout.startswith("table cache off")


def _damage_json_digit(path):
    """Change one digit of a JSON entry's payload (the N search: a table at another N would follow)."""
    data = bytearray(path.read_bytes())
    i = next(i for i in range(len(data) - 1, 0, -1) if chr(data[i]).isdigit())
    data[i] = ord("1") if data[i] != ord("1") else ord("2")
    path.write_bytes(bytes(data))


def _flip_byte(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _truncate(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


@pytest.mark.parametrize("ext, damage", [("json", _damage_json_digit), ("npz", _flip_byte), ("npz", _truncate)])
def test_a_damaged_entry_is_named_never_used_and_rebuilt(tmp_path, monkeypatch, capfd, ext, damage):
    """A changed digit in the JSON entry, a flipped byte or a truncation of an .npz: the checksum refuses the
    entry (one warning line naming it), the deck is byte-identical to one built without a cache, the entry is
    written again (the next build hits it)."""
    monkeypatch.setenv(CACHE_ENV, "off")
    reference = deck_from("two_particles")
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    deck_from("two_particles")
    entries = sorted((tmp_path / "tables").rglob(f"*.{ext}"))
    assert entries
    victim = entries[0]
    damage(victim)
    capfd.readouterr()
    again = deck_from("two_particles")
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"epd: warning: table cache entry {victim} is damaged ("), err
    assert err[0].endswith("not used, rebuilt")
    c = again._model.table_cache
    assert c.damaged == 1 and c.misses >= 1
    assert again.files == reference.files and again.text() == reference.text()
    third = deck_from("two_particles")  # rewritten whole: a hit, no warning
    assert third._model.table_cache.damaged == 0 and third._model.table_cache.misses == 0
    assert capfd.readouterr().err == ""


def test_epd_cache_dir_naming_a_file_is_one_line(tmp_path):
    import os
    import subprocess
    import sys

    f = tmp_path / "not_a_folder"
    f.write_text("x")
    for args in (["cache", "info"], ["deck", "two_particles", "-o", str(tmp_path / "d")]):
        out = subprocess.run([sys.executable, "-m", "epd.cli", *args], capture_output=True, text=True,
                             env={**os.environ, CACHE_ENV: str(f)})
        assert out.returncode == 2, out.stderr
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and CACHE_ENV in lines[0] and f"{f} is a file" in lines[0], out.stderr


def test_cache_clear_of_a_read_only_cache_says_what_it_could_not_delete(tmp_path):
    import os
    import subprocess
    import sys

    from epd.table_cache import TableCache

    mnt = tmp_path / "ro"
    mnt.mkdir()
    root = os.geteuid() == 0  # root deletes from a folder without write permission: a read-only mount then
    if root and subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mnt)],
                               capture_output=True, check=False).returncode != 0:
        pytest.skip("cannot mount a tmpfs here (needs root)")
    try:
        cache = TableCache(mnt / "tables")
        for i in range(3):
            cache.put_json(_entry_key(i), {"i": i})
        subs = [p for p in (mnt / "tables").iterdir() if p.is_dir()]
        if root:
            subprocess.run(["mount", "-o", "remount,ro", str(mnt)], check=True)
        else:
            for p in subs:
                p.chmod(0o500)
        out = subprocess.run([sys.executable, "-m", "epd.cli", "cache", "clear"], capture_output=True, text=True,
                             env={**os.environ, CACHE_ENV: str(mnt)})
        assert out.returncode == 2 and out.stdout == "", out.stdout + out.stderr
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1, out.stderr
        assert "removed 0 entries, 0.0 MB; could not delete 3 entries (first: " in lines[0]
        assert str(mnt / "tables") in lines[0] and "read-only" in lines[0].lower()
        assert len(cache.entries()) == 3
    finally:
        if root:
            subprocess.run(["umount", "-l", str(mnt)], check=False)
        else:
            for p in subs:
                p.chmod(0o700)

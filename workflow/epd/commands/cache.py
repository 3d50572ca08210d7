"""``epd cache info | clear``: the table cache (``EPD_CACHE_DIR``, default ~/.cache/epd; tables in its ``tables``).

Deck builds keep every distinct DLVO table there by content, so a campaign builds each table once. The cache is
capped at ``EPD_CACHE_MAX_MB`` (default 1000 MB): a write that takes it over evicts the least recently used
entries. ``info`` prints the folder, the number of entries, their size and the cap; ``clear`` deletes exactly the
entries epd wrote (files named like an entry that start with the entry header; nothing else, whatever folder
EPD_CACHE_DIR names) and fails (exit 2) naming what it could not delete. ``EPD_CACHE_DIR=off`` disables it; naming a file is refused.
"""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser("cache", help="show or clear the table cache (EPD_CACHE_DIR, EPD_CACHE_MAX_MB)",
                              description=__doc__.splitlines()[0])
    p.add_argument("action", choices=["info", "clear"], help="info: folder, entries, size and cap; clear: delete them")
    p.set_defaults(func=main)


def main(args) -> int:
    import os

    from ..errors import UserError
    from ..table_cache import CACHE_ENV, CACHE_MAX_ENV, TableCache, cache_max_bytes, table_cache_folder

    folder = table_cache_folder()
    if folder is None:
        print(f"table cache off ({CACHE_ENV}={os.environ.get(CACHE_ENV)}): nothing cached")
        return 0
    cap = cache_max_bytes()
    cache = TableCache(folder, max_bytes=cap)
    if args.action == "clear":
        n, size, failed = cache.clear()
        done = f"{folder}: removed {n} entries, {size / 2**20:.1f} MB"
        if failed:
            path, why = failed[0]
            raise UserError(f"{done}; could not delete {len(failed)} entries (first: {path}: {why}); "
                            "is the cache read-only?")
        print(done)
        return 0
    entries = cache.entries()
    size = sum(b for _, b, _ in entries)
    where = "" if os.environ.get(CACHE_ENV) else f" (default; set {CACHE_ENV} to move it)"
    print(f"folder: {folder}{where}")
    over = "; over the cap: the next write evicts down to 90 %" if size > cap else ""
    print(f"entries: {len(entries)}, {size / 2**20:.1f} MB of {cap / 2**20:.0f} MB ({CACHE_MAX_ENV}; least recently "
          f"used evicted on write{over})")
    return 0

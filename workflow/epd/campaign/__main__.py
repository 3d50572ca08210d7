"""``python -m epd.campaign``: the commands the campaign rules call.

    python -m epd.campaign finish PARTIAL FINAL        move a completed run folder into place
    python -m epd.campaign table MANIFEST -o CSV       the aggregate table (one row per run)
    python -m epd.campaign figure CSV MANIFEST -o PNG  the phase diagram drawn from the table

Errors print one line and exit 1 (a missing or failed run names its folder).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import InputError, UserError
from .table import finish_run, read_table, rows, write_table


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m epd.campaign", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    f = sub.add_parser("finish", help="move a completed run folder into place")
    f.add_argument("partial")
    f.add_argument("final")
    t = sub.add_parser("table", help="aggregate table of a campaign")
    t.add_argument("manifest")
    t.add_argument("--root", default=".", help="the workflow's working directory")
    t.add_argument("-o", "--output", required=True)
    g = sub.add_parser("figure", help="phase diagram from the aggregate table")
    g.add_argument("table")
    g.add_argument("manifest")
    g.add_argument("-o", "--output", required=True)
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.cmd == "finish":
            out = finish_run(args.partial, args.final)
            print(f"epd.campaign: run completed: {out}")
        elif args.cmd == "table":
            man = json.loads(Path(args.manifest).read_text())
            rs = rows(man, args.root)
            write_table(rs, man["axes"], args.output)
            print(f"epd.campaign: {args.output}: {len(rs)} runs of campaign {man['campaign']}")
        else:
            from ..plotting.phase_diagram import plot_phase_diagram

            man = json.loads(Path(args.manifest).read_text())
            fig = man.get("figure") or {}
            # a campaign of labelled points (points:) is drawn over its labels, one column each
            labelled = any("label" in p for p in man["points"])
            pts = plot_phase_diagram(read_table(args.table), ["label"] if labelled else man["axes"], args.output,
                                     title=fig.get("title", f"campaign {man['campaign']}"),
                                     xlog=False if labelled else fig.get("xlog"), ylog=fig.get("ylog"))
            print(f"epd.campaign: {args.output}: {len(pts)} points")
    except (InputError, UserError, OSError, KeyError, ValueError) as exc:
        print(f"epd.campaign {args.cmd}: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

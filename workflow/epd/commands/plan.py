"""``epd plan CONFIG...``: what each campaign's runs cost before they run, and what is left of it.

CONFIG are workflow config files with ``campaigns`` (e.g. ``config/campaigns/fig3_triplet.yaml``; later
files win, as with snakemake --configfile). For each campaign, per point: its runs and those done in the
working directory (``--root``), one run's time step, steps and atom-steps (the deck's own time step, built
without its tables: about 0.1 s a point), the ns per atom-step measured on completed runs there, and the
CPU time left. Point folders that are no longer points of the campaign are listed; nothing is deleted
(see epd.campaign.plan).
"""

from __future__ import annotations

import os


def register(subparsers) -> None:
    p = subparsers.add_parser("plan", help="what a campaign's runs cost before they run, and what is left of it",
                              description=__doc__.splitlines()[0])
    p.add_argument("config", nargs="+", help="workflow config files with campaigns (later files win)")
    p.add_argument("--campaign", action="append", metavar="NAME", help="only this campaign (repeatable)")
    p.add_argument("--root", default=".", help="the workflow's working directory, where results/ is (default: .)")
    p.add_argument("--ns-per-atom-step", type=float, metavar="NS",
                   help="CPU ns per atom-step to estimate with (default: measured on the completed runs under --root)")
    p.add_argument("--cores", type=int, default=os.cpu_count() or 1, help="cores the runs share (default: this machine's)")
    p.set_defaults(func=main)


def main(args) -> int:
    from pathlib import Path

    import yaml

    from ..campaign import load_campaign
    from ..campaign.plan import format_plan, orphan_folders, plan_campaign
    from ..campaign.refine import format_refinement, refine_campaign, refinement_cpu_per_point_s
    from ..errors import InputError, UserError

    if args.ns_per_atom_step is not None and not args.ns_per_atom_step > 0:
        raise InputError("--ns-per-atom-step", args.ns_per_atom_step, "a number > 0 (ns of CPU per atom-step)")
    if args.cores < 1:
        raise InputError("--cores", args.cores, "an integer >= 1")
    root = Path(args.root)
    if not root.is_dir():
        raise InputError("--root", args.root, "an existing folder (the workflow's working directory)")
    specs: dict = {}
    for path in args.config:
        doc = yaml.safe_load(Path(path).read_text()) or {}
        if not isinstance(doc, dict) or not isinstance(doc.get("campaigns", {}), dict):
            raise UserError(f"{path}: not a workflow config (a mapping with `campaigns: {{name: ...}}`)")
        specs.update(doc.get("campaigns") or {})
    names = args.campaign or list(specs)
    if not names:
        raise UserError(f"{', '.join(args.config)}: no campaigns")
    unknown = [n for n in names if n not in specs]
    if unknown:
        raise InputError("--campaign", unknown[0], f"one of {', '.join(specs)}")
    for i, name in enumerate(names):
        campaign = load_campaign(name, specs[name], workdir=root)
        refined = refine_campaign(campaign, root)  # a campaign with `refine:`: its points so far
        campaign = refined.campaign
        points = plan_campaign(campaign, root, args.ns_per_atom_step)
        print(("\n" if i else "") + format_plan(campaign, points, orphan_folders(campaign, root), args.cores))
        if refined.refine.levels:
            print(format_refinement(refined, refinement_cpu_per_point_s(points)))
    return 0

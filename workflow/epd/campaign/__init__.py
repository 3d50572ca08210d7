"""Campaigns: sweeps of a base scene over scene keys into run points, tables and phase diagrams.

The Snakemake rules (workflow/rules/campaign.smk) only declare files and call into this package:

- :mod:`epd.campaign.spec`: load and check a campaign of the config, expand its axes into points
  with content-hashed ids, write each run's scene;
- :mod:`epd.campaign.table`: finish a run folder atomically, the aggregate table (one row per run),
  the per-point summary of replicas;
- :mod:`epd.campaign.plan`: what a campaign's runs cost before they run and what is left of it
  (``epd plan``);
- :mod:`epd.campaign.refine`: adaptive boundary refinement (``refine:``), points added between neighbours
  that differ; :mod:`epd.campaign.tc`: the table's t_c columns (simulated, else predicted);
- :mod:`epd.plotting.phase_diagram`: the Fig. 4 style diagram drawn from the table;
- ``python -m epd.campaign table|figure|finish``: what the rules' shell commands call.
"""

from .spec import Campaign, Point, Run, axis_values, load_campaign, point_id, write_point_scene
from .table import finish_run, read_table, rows, summarise, tc_class, write_table

__all__ = ["Campaign", "Point", "Run", "axis_values", "finish_run", "load_campaign", "point_id", "read_table",
           "rows", "summarise", "tc_class", "write_point_scene", "write_table"]

"""The reproduction report (docs/reproduction.md): run summaries, statistics, boundaries, markdown, figures.

- :mod:`epd.report.summary`: the small per-run JSON kept with the report (from run.json, analysis.json
  and the Snakemake benchmark files);
- :mod:`epd.report.numbers`: every rendered number as an entry of numbers.json (statistic, quantity,
  run ids), and its recomputation;
- :mod:`epd.report.boundaries`: where our phase boundaries lie on a campaign's grid;
- :mod:`epd.report.figures`: Fig. 3 packings and bars, Fig. 4 diagrams with the paper's boundaries;
- :mod:`epd.report.build`: the page (epd/report/templates/reproduction.md + config prose).

The rules are in workflow/rules/report.smk; the configs are config/report.yaml and report_tiny.yaml.
"""

# Paper Fig. 4a at full resolution, for a cluster: 300 particles in 40 x 60 um (the paper's scene),
# Mg(OH)2 0.01..10 mM (9 values, log) x area fraction 0.1..0.5 (5) x 3 seeds = 135 runs of 2 s.
#   .venv/bin/snakemake --profile workflow/profiles/slurm --configfile config/campaigns/fig4a_cluster.yaml
scenes: []
campaigns:
  fig4a:
    description: Fig. 4a, full resolution
    base_scene: paper_stable
    set:
      numerics.table_max_points: 60000
      process.duration_s: 2.0
    axes:
      suspension.mg_mM: {start: 0.01, stop: 10.0, num: 9, scale: log}
      domain.suspension.fraction: {start: 0.1, stop: 0.5, num: 5}
    seeds: [1, 2, 3]
    preset: balanced
    resources:
      run: {runtime_min: 720, mem_mb: 4000}
    figure: {title: "Fig. 4a: pH 4, 0.2 mA/cm2, 2 s", xlog: true}

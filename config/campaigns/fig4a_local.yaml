# Paper Fig. 4a at a resolution this machine runs (2 cores): Mg(OH)2 concentration x particle area
# fraction at pH 4, 0.2 mA/cm2, 2 s of current; 80 particles in a 20 x 30 um box (the paper: 300 in
# 40 x 60), one seed. Boundaries to look for (physics.md): stable below ~0.1 mM, coagulated above 2.7 mM.
#   .venv/bin/snakemake --profile workflow/profiles/local --configfile config/campaigns/fig4a_local.yaml
# The fast numerics preset (numerics.preset) needs an epd whose scenes have that key.
scenes: []
campaigns:
  fig4a_local:
    description: Fig. 4a, machine resolution
    base_scene: paper_stable
    set:
      particles.count: 80
      domain.size_um: [20.0, 30.0]
      numerics.table_max_points: 60000
      process.duration_s: 2.0
    axes:
      suspension.mg_mM: [0.02, 0.1, 0.5, 3.5]
      domain.suspension.fraction: [0.2, 0.4]
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "Fig. 4a: pH 4, 0.2 mA/cm2, 2 s (80 particles)", xlog: true}

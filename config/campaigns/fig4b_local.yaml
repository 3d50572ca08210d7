# Paper Fig. 4b at machine resolution: initial pH x particle area fraction (Mg(OH)2 0.02 mM,
# 0.2 mA/cm2, 2 s; 80 particles in 20 x 30 um, one seed). Paper: < 3 flocculated, 3..4.5 stable,
# > 4.5 fast coagulation.
scenes: []
campaigns:
  fig4b_local:
    description: Fig. 4b, machine resolution
    base_scene: paper_stable
    set:
      particles.count: 80
      domain.size_um: [20.0, 30.0]
      numerics.table_max_points: 60000
      numerics.table_inner_overlap: 0.04   # pH 5.5 / 1.6 mA/cm2 press contacts deeper (the deck says so)
      process.duration_s: 2.0
    axes:
      suspension.ph0: [2.5, 3.5, 4.5, 5.5]
      domain.suspension.fraction: [0.2, 0.4]
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "Fig. 4b: Mg(OH)2 0.02 mM, 0.2 mA/cm2, 2 s (80 particles)", xlog: false}

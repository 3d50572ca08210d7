# Paper Fig. 4c at machine resolution: current density x particle area fraction without electrolyte
# (Mg(OH)2 0), pH 4, 2 s; 80 particles in 20 x 30 um, one seed. Paper: < 0.4 mA/cm2 stable (t_c very
# long), 0.4..0.8 stable with t_c < 30 s, > 0.8 flocculated with t_c < 10 s, > 1.3 fast coagulation.
scenes: []
campaigns:
  fig4c_local:
    description: Fig. 4c, machine resolution
    base_scene: paper_stable
    set:
      particles.count: 80
      domain.size_um: [20.0, 30.0]
      suspension.mg_mM: 0.0
      numerics.table_max_points: 60000
      numerics.table_inner_overlap: 0.04   # pH 5.5 / 1.6 mA/cm2 press contacts deeper (the deck says so)
      process.duration_s: 2.0
    axes:
      process.current_density_mA_cm2: [0.2, 0.6, 1.0, 1.6]
      domain.suspension.fraction: [0.2, 0.4]
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "Fig. 4c: no electrolyte, pH 4, 2 s (80 particles)", xlog: false}

# Paper Fig. 4c at full resolution (cluster): current density 0.2..2.0 mA/cm2 (10 values) x area
# fraction 0.1..0.5 (5) x 3 seeds = 150 runs of the paper's 300-particle scene without electrolyte, 2 s.
scenes: []
campaigns:
  fig4c:
    description: Fig. 4c, full resolution
    base_scene: paper_stable
    set:
      suspension.mg_mM: 0.0
      numerics.table_max_points: 60000
      numerics.table_inner_overlap: 0.04   # pH 5.5 / 1.6 mA/cm2 press contacts deeper (the deck says so)
      process.duration_s: 2.0
    axes:
      process.current_density_mA_cm2: {start: 0.2, stop: 2.0, num: 10}
      domain.suspension.fraction: {start: 0.1, stop: 0.5, num: 5}
    seeds: [1, 2, 3]
    preset: balanced
    resources:
      run: {runtime_min: 720, mem_mb: 4000}
    figure: {title: "Fig. 4c: no electrolyte, pH 4, 2 s", xlog: false}

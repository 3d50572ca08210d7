# Paper Fig. 4b at full resolution (cluster): initial pH 2..6 (9 values) x area fraction 0.1..0.5 (5)
# x 3 seeds = 135 runs of the paper's 300-particle scene, 2 s each.
scenes: []
campaigns:
  fig4b:
    description: Fig. 4b, full resolution
    base_scene: paper_stable
    set:
      numerics.table_max_points: 60000
      numerics.table_inner_overlap: 0.04   # pH 5.5 / 1.6 mA/cm2 press contacts deeper (the deck says so)
      process.duration_s: 2.0
    axes:
      suspension.ph0: {start: 2.0, stop: 6.0, num: 9}
      domain.suspension.fraction: {start: 0.1, stop: 0.5, num: 5}
    seeds: [1, 2, 3]
    preset: balanced
    resources:
      run: {runtime_min: 720, mem_mb: 4000}
    figure: {title: "Fig. 4b: Mg(OH)2 0.02 mM, 0.2 mA/cm2, 2 s", xlog: false}

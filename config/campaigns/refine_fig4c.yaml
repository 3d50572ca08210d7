# Paper Fig. 4c by adaptive boundary refinement (docs/phase_diagrams.md): the cluster scene (300 particles in
# 40 x 60 um, no electrolyte, pH 4, 2 s), current density 0.2..1.8 mA/cm2 coarse in 5 values, refined twice
# to 0.1 mA/cm2 (the fine grid, 17 values, holds the paper's 0.4, 0.8 and 1.3) where neighbours differ in
# state or t_c class, x area fraction 0.1..0.5 (5) x 3 seeds. Repeat the invocation until nothing is left:
#   .venv/bin/snakemake --profile workflow/profiles/slurm --configfile config/campaigns/refine_fig4c.yaml
scenes: []
campaigns:
  fig4c_refine:
    description: Fig. 4c, coarse grid refined at its boundaries
    base_scene: paper_stable
    set:
      suspension.mg_mM: 0.0
      numerics.table_max_points: 60000
      numerics.table_inner_overlap: 0.04   # pH 5.5 / 1.6 mA/cm2 press contacts deeper (the deck says so)
      process.duration_s: 2.0
    axes:
      process.current_density_mA_cm2: {start: 0.2, stop: 1.8, num: 5}
      domain.suspension.fraction: {start: 0.1, stop: 0.5, num: 5}
    seeds: [1, 2, 3]
    preset: balanced
    refine:
      axes: [process.current_density_mA_cm2]
      levels: 2
      by: [state, tc_class]
    resources:
      run: {runtime_min: 720, mem_mb: 4000}
    figure: {title: "Fig. 4c refined: no electrolyte, pH 4, 2 s", xlog: false}

# The Fig. 3 triplet of issue 10 (stable, flocculated, coagulated; 300 particles, 3 seeds each) at the balanced
# preset, and the same with the lever measured in docs/studies/accuracy.md for the coagulated point (a contact 6x softer;
# the other lever, the DLVO well at 0.2/kappa for stable and flocculated, is balanced's own since the 8-seed
# rows of the accuracy study). Timed on 2 cores with
#   nice .venv/bin/snakemake results/campaigns/fig3_triplet/table.csv --profile workflow/profiles/local --configfile config/campaigns/fig3_triplet.yaml
# (and .../fig3_triplet_levers/table.csv); docs/studies/accuracy.md, "The Fig. 3 triplet at the balanced preset".
scenes: []
campaigns:
  fig3_triplet:
    description: 'Fig. 3 triplet at the balanced preset (re-timed)'
    base_scene: fig3_stable
    points:
    - label: stable
    - label: flocculated
      suspension.mg_mM: 0.5
      process.current_density_mA_cm2: 1.5
    - label: coagulated
      suspension.mg_mM: 8.0
      process.current_density_mA_cm2: 20.0
      process.duration_s: 1.5
    seeds: [1, 2, 3]
    preset: balanced
    resources:
      run: {runtime_min: 240, mem_mb: 3000}
  fig3_triplet_levers:
    description: 'Fig. 3 triplet at the balanced preset with the softer coagulated contact'
    base_scene: fig3_stable
    points:
    - label: stable
    - label: flocculated
      suspension.mg_mM: 0.5
      process.current_density_mA_cm2: 1.5
    - label: coagulated
      suspension.mg_mM: 8.0
      process.current_density_mA_cm2: 20.0
      process.duration_s: 1.5
      numerics.contact_softening: 3.3e-07
      numerics.table_inner_overlap: 0.2
    seeds: [1, 2, 3]
    preset: balanced
    resources:
      run: {runtime_min: 240, mem_mb: 3000}

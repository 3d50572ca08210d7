# Fig. 3b of the paper (flocculated state), one of three deposits grown at EQUAL FIELD (see fig3_stable.yaml for why).
# Conditions: pH 4, Mg(OH)2 0.5 mmol/l (the paper's flocculated range, Fig. 4a 0.1-2.7 mM; as paper_flocculated),
# 1.50 mA/cm^2 (inside the paper's current range 0.2-1.6; it sets the bulk field E0 = j/sigma = 491 V/m, drift
# 11.7 um/s, as in fig3_stable and fig3_coagulated), 2 s, 300 particles in 40 x 60 um at area fraction 0.3.
# Felt landscape (tables as LAMMPS applies them, cutoff rule 0.05 kT): bulk bin barrier 173 kT at 3.7 nm and a
# secondary well -6.9 kT at 40 nm; the counter-ions of the electrolysis deepen it near the cathode (pH 4.5, 1/kappa
# 4.7 nm at 2 s): barrier 78 kT, well -15 kT at 21.5 nm. Flocculated in every bin: the paper's "weakly bound in a
# secondary minimum", initially flocculated (the paper: aggregate size then depends on the suspension's age).
# Numerics as fig3_coagulated (h_min 2 nm, contact softening 2e-6, table_inner_overlap 0.1; see there why).
name: fig3_flocculated
description: Paper Fig. 3b, flocculated (pH 4, Mg(OH)2 0.5 mM, 1.5 mA/cm2 = bulk field 491 V/m, 2 s)
particles: {count: 300}
suspension: {ph0: 4.0, mg_mM: 0.5}
process: {current_density_mA_cm2: 1.5, duration_s: 2.0}
domain:
  dimension: 2
  size_um: [40.0, 60.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 2.0e-6, h_min_nm: 2.0, dt_safety: 1.0, table_inner_overlap: 0.1, table_max_points: 60000, state_bins: 8, callback_interval: 100}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

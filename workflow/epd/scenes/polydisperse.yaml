# Beyond the paper: polydisperse particles. Radii log-normal in number, median 420 nm (the paper's size),
# geometric standard deviation 1.2 (sigma = ln 1.2 = 0.18: 68 % of the radii within 350..504 nm), discretised
# into 4 equal-probability classes whose radii are the classes' volume-mean radii (337, 397, 446, 537 nm;
# epd.scene.lognormal_size_classes), so the mean particle volume is the distribution's. Otherwise the fast
# stable conditions of deposit_3d in 2D: pH 4, no Mg(OH)2, 1.0 mA/cm2, 300 particles in 40 x 60 um.
# 16 atom types (4 classes x 4 state bins), 136 pair tables. Cost: docs/reproduction_beyond_notes.md.
name: polydisperse
description: 2D stable deposit of log-normal particles (median 420 nm, geometric sd 1.2, 4 classes)
particles:
  count: 300
  size_distribution: {median_nm: 420.0, geometric_sd: 1.2, classes: 4}
suspension: {ph0: 4.0, mg_mM: 0.0}
process: {current_density_mA_cm2: 1.0, duration_s: 1.0}
domain:
  dimension: 2
  size_um: [40.0, 60.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, h_min_nm: 2.0, dt_safety: 1.0, state_bins: 4, callback_interval: 100}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

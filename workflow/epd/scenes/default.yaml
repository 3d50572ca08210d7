# The README's main job: a small 2D deposition (80 particles at area fraction 0.3, 1 s of current), ~2 min.
name: default
description: Small 2D EPD of ZrO2 at pH 4, 0.2 mA/cm2 (80 particles, 1 s)
particles: {count: 80}
suspension: {ph0: 4.0, mg_mM: 0.02}
process: {current_density_mA_cm2: 0.2, duration_s: 1.0}
domain:
  dimension: 2
  size_um: [20.0, 30.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, state_bins: 4, callback_interval: 200}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

# The polydisperse scene (workflow/epd/scenes/polydisperse.yaml) with one radius, 420 nm: its monodisperse twin,
# which the reproduction report (config/report.yaml, section polydisperse) compares it with.
name: monodisperse_twin
description: "the polydisperse scene with one radius (420 nm), its monodisperse twin"
particles:
  count: 300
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

# The tests' campaign base: 30 particles in a 12 x 16 um box, 2 ms of current (a few thousand steps).
# Not physics: a real, fast LAMMPS run with every effect of the paper scenes, for pipeline tests.
name: tiny
description: Tiny 2D EPD for pipeline tests (30 particles, 2 ms)
particles: {count: 30}
suspension: {ph0: 4.0, mg_mM: 0.02}
process: {current_density_mA_cm2: 0.2, duration_s: 0.002}
domain:
  dimension: 2
  size_um: [12.0, 16.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, h_min_nm: 2.0, dt_safety: 1.0, table_max_points: 60000, state_bins: 2, callback_interval: 200}
outputs: {dump_interval_s: 0.0005, thermo_interval_s: 0.0005, restart_interval_s: 0.001}

# Two particles 0.9 um apart (surface gap 60 nm), DLVO only, no noise: for force checks.
name: two_particles
description: Two ZrO2 particles, DLVO tables only, deterministic
particles:
  count: 2
  positions_um: [[10.0, 10.0], [10.9, 10.0]]
suspension: {ph0: 4.0, mg_mM: 1.0}
process: {current_density_mA_cm2: 0.0, duration_s: 0.001}
domain: {size_um: [20.0, 20.0]}
effects: [van_der_waals, double_layer, drag]
integrator: brownian
numerics: {table_tolerance: 1.0e-4}
outputs: {dump_interval_s: 0.0001, thermo_interval_s: 0.0001, restart_interval_s: 0.0005}

# One particle drifting toward the cathode at the Henry mobility times the bulk field, no noise.
name: drift
description: One particle, electrophoresis against Stokes drag, deterministic
particles:
  count: 1
  positions_um: [[10.0, 40.0]]
suspension: {ph0: 4.0, mg_mM: 0.02}
process: {current_density_mA_cm2: 0.2, duration_s: 0.1}
domain: {size_um: [20.0, 60.0]}
effects: [drag, drift]
integrator: brownian
numerics: {dt_s: 1.0e-5}
outputs: {dump_interval_s: 0.01, thermo_interval_s: 0.01, restart_interval_s: 0.05}

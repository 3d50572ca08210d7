# Free particles (no interactions): Brownian motion only, MSD = 4 D t in 2D.
name: diffusion
description: Free Brownian particles, no interactions
particles: {count: 400}
suspension: {ph0: 4.0}
process: {current_density_mA_cm2: 0.0, duration_s: 1.0}
domain:
  size_um: [200.0, 200.0]
  suspension: {y_min_um: 50.0, fraction: 0.02}
effects: [drag, brownian]
integrator: brownian
numerics: {dt_s: 1.0e-4}
outputs: {dump_interval_s: 0.01, thermo_interval_s: 0.01, restart_interval_s: 0.1}

# The README's main job: a small 2D deposition (140 particles at area fraction 0.3, 1 s of current), ~1-2 min.
# 0.4 mA/cm2 (twice the paper scenes' current) grows a deposit thick enough in 1 s for its band
# (one diameter off the cathode, below the rough front) to hold ~60 particles: packing density and psi6 are measured.
name: default
description: Small 2D EPD of ZrO2 at pH 4, 0.4 mA/cm2 (140 particles, 1 s)
particles: {count: 140}
suspension: {ph0: 4.0, mg_mM: 0.02}
process: {current_density_mA_cm2: 0.4, duration_s: 1.0}
domain:
  dimension: 2
  size_um: [16.0, 30.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, state_bins: 4, callback_interval: 200}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

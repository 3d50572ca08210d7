# Paper section 4, Fig. 4a: pH 4, 0.2 mA/cm^2, 2 s of current, 300 particles in 2D;
# Mg(OH)2 0.02 mmol/l (stable < 0.1, flocculated 0.1..2.7, coagulated > 2.7 mmol/l).
name: paper_stable
description: Paper Fig. 4a, stable state (pH 4, 0.2 mA/cm2, Mg(OH)2 0.02 mM, 2 s)
particles: {count: 300}
suspension: {ph0: 4.0, mg_mM: 0.02}
process: {current_density_mA_cm2: 0.2, duration_s: 2.0}
domain:
  dimension: 2
  size_um: [40.0, 60.0]
  suspension: {y_min_um: 1.0, fraction: 0.1}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, state_bins: 8, callback_interval: 100}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

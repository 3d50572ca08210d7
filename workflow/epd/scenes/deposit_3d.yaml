# Beyond the paper: a 3D deposit. The paper's stable conditions that deposit fast: pH 4, no Mg(OH)2,
# 1.0 mA/cm2 (bulk field 1825 V/m, drift ~40 um/s). 800 spheres of 420 nm in a 10 x 30 x 10 um box
# (x, z periodic; cathode y = 0) start at volume fraction 0.3 in y = 1..9.3 um; all have deposited by
# 0.26 s into a deposit ~4.8 um (5.7 diameters) thick, whose band (one diameter off the cathode, below
# the rough front) holds ~450 particles. Measured (this machine, loaded, 1 core): 180 s wall for the
# 1 M steps, 4.4e6 atom-steps/s. Volume packing 0.51 and global Q6 0.08, local q6 0.42: an amorphous
# packing whose neighbours keep 50-70 nm electrostatic gaps (the 333 kT barrier); with the diameter
# enlarged by the median gap it is 0.62, near random close packing (0.64). docs/reproduction_beyond_notes.md.
name: deposit_3d
description: 3D stable deposit (pH 4, no Mg(OH)2, 1.0 mA/cm2, 800 particles, 0.5 s)
particles: {count: 800}
suspension: {ph0: 4.0, mg_mM: 0.0}
process: {current_density_mA_cm2: 1.0, duration_s: 0.5}
domain:
  dimension: 3
  size_um: [10.0, 30.0, 10.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, h_min_nm: 2.0, dt_safety: 1.0, state_bins: 4, callback_interval: 100}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

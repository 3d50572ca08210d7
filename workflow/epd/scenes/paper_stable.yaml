# Paper section 4, Fig. 4a: pH 4, 0.2 mA/cm^2, 2 s of current, 300 particles in 2D at a particle
# area fraction of 0.3 in the zone ahead of the cathode (the diagrams' second axis).
# Mg(OH)2 0.02 mmol/l. Felt bulk pair landscape (the tables as LAMMPS applies them, cutoff rule 0.05 kT): a 324 kT
# barrier at 5.7 nm, a 0.5 kT secondary well at 179 nm (at most 1.9 kT in the state bins near the cathode): stable.
# The paper's boundaries (stable < 0.1, coagulated > 2.7 mmol/l) follow from the same landscape.
# Numerics are the same in all three: h_min 2 nm keeps a 58-204 kT deep (irreversible) primary minimum
# but presses a 4x softer contact than 0.4 nm, and dt = the smallest limit (dt_safety 1); 2 s of
# coagulation take 53 M steps (dt 3.8e-8 s, the contact limit of clusters in the primary minimum, gamma/(3 k_Hertz)).
name: paper_stable
description: Paper Fig. 4a, stable state (pH 4, 0.2 mA/cm2, Mg(OH)2 0.02 mM, 2 s)
particles: {count: 300}
suspension: {ph0: 4.0, mg_mM: 0.02}
process: {current_density_mA_cm2: 0.2, duration_s: 2.0}
domain:
  dimension: 2
  size_um: [40.0, 60.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, h_min_nm: 2.0, dt_safety: 1.0, state_bins: 8, callback_interval: 100}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

# Fig. 3a of the paper (stable state), read as one of three deposits grown at EQUAL FIELD (equal mass flow).
# Conditions: pH 4, Mg(OH)2 0.02 mmol/l (the paper's stable electrolyte, Fig. 4a < 0.1 mM), 0.318 mA/cm^2 (inside the
# paper's stable current range, Fig. 4c < 0.4 mA/cm^2), 2 s, 300 particles in 40 x 60 um at area fraction 0.3.
# Why equal field: the paper gives a deposit packing for all three states but never states its field; with
# E = j/sigma at its 0.2 mA/cm^2, flocculated (0.5 mM) and coagulated (8 mM) suspensions drift at 1.5 and 0.1 um/s
# and form no deposit in 2 s. The paper names "mass-flow" as a control of its own beside current density, and a
# stable deposit's packing depends on the field that presses it (0.74 at 491 V/m, 0.82 at 1825 V/m, 100-particle
# probes), so the three states are compared at one bulk field, E0 = j/sigma = 491 V/m (drift 11.7 um/s), set by
# the current: 0.318 / 1.50 / 20 mA/cm^2 at 0.02 / 0.5 / 8 mM. The field near the cathode then follows the same
# history in all three (491 -> 250 -> 200 -> 160 V/m at 0, 0.5, 1, 2 s) under the paper closure.
# Felt landscape (tables as LAMMPS applies them, cutoff rule 0.05 kT): bulk bin barrier 323 kT at 5.6 nm, secondary
# well -0.54 kT at 176 nm; cathode bin (pH 4.7 at 2 s) barrier 201 kT, well -2.8 kT at 73 nm: stable in every bin.
# Numerics as fig3_coagulated (h_min 2 nm, contact softening 2e-6, table_inner_overlap 0.1; see there why).
name: fig3_stable
description: Paper Fig. 3a, stable (pH 4, Mg(OH)2 0.02 mM, 0.318 mA/cm2 = bulk field 491 V/m, 2 s)
particles: {count: 300}
suspension: {ph0: 4.0, mg_mM: 0.02}
process: {current_density_mA_cm2: 0.318, duration_s: 2.0}
domain:
  dimension: 2
  size_um: [40.0, 60.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 2.0e-6, h_min_nm: 2.0, dt_safety: 1.0, table_inner_overlap: 0.1, table_max_points: 60000, state_bins: 8, callback_interval: 100}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

# Fig. 3c of the paper (coagulated state), one of three deposits grown at EQUAL FIELD (see fig3_stable.yaml for why).
# Conditions: pH 4, Mg(OH)2 8 mmol/l (the paper's coagulated range, Fig. 4a > 2.7 mM; as paper_coagulated),
# 20 mA/cm^2 (12.5x the paper's largest current: here only the handle that sets the bulk field E0 = j/sigma =
# 491 V/m, drift 11.7 um/s, as in fig3_stable and fig3_flocculated; under the paper closure the surface pH rises
# only to 4.4 in 1 s), 1 s, 300 particles in 40 x 60 um at area fraction 0.3.
# Felt landscape (tables as LAMMPS applies them, cutoff rule 0.05 kT): no barrier and no secondary well in any bin,
# the deepest well at contact (-208 kT in the bulk, -298 kT at the cathode, where the counter-ions screen to
# 1/kappa 1.4 nm): coagulated in the primary minimum. Probe (100 particles, 13.33 x 60 um, dt 3.5e-8 s): t_c 7 ms,
# clusters drawn onto the cathode (the paper's "loose colloid network"), all deposited by 0.68 s, band packing 0.41.
# Numerics: h_min 2 nm, softening 1e-5 and dt = the smallest limit (dt_safety 1) as the paper scenes;
# table_inner_overlap 0.03 (the Hertz overlap in the deepest well under its 2.7e-10 N load is 0.65 % of the contact
# distance). The step must resolve the collective modes of a coagulated cluster, not one contact: a bonded pair's
# relative coordinate has twice a particle's mobility. Measured at 300 particles: 0.5 x the one-contact limit
# gamma/k (1.07e-7 s at 1.5 s) stopped with "Pair distance < table inner cutoff" at 0.079 s (0.95-1.0 x within 3 ms).
# Today's decks take the DLVO-well limit, 1.9e-8 s (53 M steps); a contact-cluster limit such as
# gamma/(3 k) ~ 3.6e-8 s (numerics branch) gives ~28 M steps. Never run it at the one-contact limit.
name: fig3_coagulated
description: Paper Fig. 3c, coagulated (pH 4, Mg(OH)2 8 mM, 20 mA/cm2 = bulk field 491 V/m, 1 s)
particles: {count: 300}
suspension: {ph0: 4.0, mg_mM: 8.0}
process: {current_density_mA_cm2: 20.0, duration_s: 1.0}
domain:
  dimension: 2
  size_um: [40.0, 60.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: brownian
numerics: {contact_softening: 1.0e-5, h_min_nm: 2.0, dt_safety: 1.0, table_inner_overlap: 0.03, state_bins: 8, callback_interval: 100}
outputs: {dump_interval_s: 0.02, thermo_interval_s: 0.01, restart_interval_s: 0.1}

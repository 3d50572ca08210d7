# Beyond the paper: the inertial integrator (dem, the paper's Eqs. 1-3: Newton + Stokes drag + Langevin noise)
# against the overdamped one (brownian) on the same small stable 2D deposit; integrator_brownian.yaml is the
# twin, identical but for the integrator, its time step and the callback interval (both update the pH
# state every 50 us of simulated time). dem resolves the momentum relaxation m/gamma = 0.23 us with
# dt = 2.3e-8 s (m/gamma / 10; its stability limit 2 m/gamma is 4.6e-7 s), so it takes 13 M steps
# where brownian takes 0.6 M (dt 5e-7 s, the contact limit). pH 4, no Mg(OH)2, 1.0 mA/cm2, 80 particles.
# The analytic check (MSD and drift velocity): tests/effects/test_effect_dem_vs_brownian.py, test_effect_drag.py.
name: integrator_dem
description: Small stable 2D deposit (80 particles, pH 4, 1.0 mA/cm2, 0.3 s), dem integrator
particles: {count: 80}
suspension: {ph0: 4.0, mg_mM: 0.0}
process: {current_density_mA_cm2: 1.0, duration_s: 0.3}
domain:
  dimension: 2
  size_um: [16.0, 30.0]
  suspension: {y_min_um: 1.0, fraction: 0.3}
effects: [van_der_waals, double_layer, contact, drag, brownian, drift, electrolysis, electrode]
integrator: dem
numerics: {contact_softening: 1.0e-5, h_min_nm: 2.0, state_bins: 4, dt_s: 2.3e-8, callback_interval: 2174}
outputs: {dump_interval_s: 0.01, thermo_interval_s: 0.01, restart_interval_s: 0.1}

# Beyond the paper (issue 13): both pH closures and both base profiles in simulations, at machine resolution.
# Fig. 4c's conditions (pH 4, no Mg(OH)2, 80 particles in 20 x 30 um, area fraction 0.3, 2 s) swept over the
# current density, once per closure (suspension.closure paper | equilibrium) with the linear Nernst profile
# (Eq. 13), and once more with the exact ierfc profile under the equilibrium closure (under the paper's
# closure the surface pH stays below 5.3 at 2 s, so the profile cannot change a state there).
# 4 + 4 + 4 = 12 runs, one seed. Surface pH at 2 s (epd ph): paper 4.65 / 5.26 at 0.2 / 1.0 mA/cm2;
# equilibrium 10.39 / 11.21 (it passes the IEP 6.3 after 0.17 / 0.0067 s). Measured at 1.0 mA/cm2 (1 core,
# loaded): paper closure 2 s = 4 M steps in 150 s; equilibrium closure at dt_safety 0.5, 0.5 s = 12.8 M steps
# in 253 s, so its 1 s points take ~8-9 min. docs/reproduction_beyond_notes.md.
scenes: []
campaigns:
  closures_paper:
    description: pH closure of the paper, linear profile (Fig. 4c conditions)
    base_scene: paper_stable
    set: &common
      particles.count: 80
      domain.size_um: [20.0, 30.0]
      suspension.mg_mM: 0.0
      suspension.closure: paper
      numerics.table_max_points: 60000
      numerics.table_inner_overlap: 0.04
      process.duration_s: 2.0
    axes: &axes
      process.current_density_mA_cm2: [0.2, 0.6, 1.0, 1.6]
      domain.suspension.fraction: [0.3]
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "paper closure, linear profile: pH 4, no electrolyte, 2 s (80 particles)", xlog: false}
  closures_equilibrium:
    description: water-equilibrium closure, linear profile (Fig. 4c conditions)
    base_scene: paper_stable
    set:
      <<: *common
      suspension.closure: equilibrium
      # particles on both sides of the IEP heterocoagulate (-900 kT at contact): at the contact limit
      # (dt_safety 1, the fast preset) the 1.0 mA/cm2 point overlapped past the table at t = 0.018 s
      numerics.dt_safety: 0.5
      process.duration_s: 1.0   # the alkaline front has pushed every particle off the cathode by 0.06 s
    axes: *axes
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "equilibrium closure, linear profile: pH 4, no electrolyte, 2 s (80 particles)", xlog: false}
  closures_equilibrium_ierfc:
    description: water-equilibrium closure, exact ierfc profile (Fig. 4c conditions)
    base_scene: paper_stable
    set:
      <<: *common
      suspension.closure: equilibrium
      # particles on both sides of the IEP heterocoagulate (-900 kT at contact): at the contact limit
      # (dt_safety 1, the fast preset) the 1.0 mA/cm2 point overlapped past the table at t = 0.018 s
      numerics.dt_safety: 0.5
      process.duration_s: 1.0   # the alkaline front has pushed every particle off the cathode by 0.06 s
      effects: [van_der_waals, double_layer, contact, drag, brownian, drift, {electrolysis: {profile: exact}},
                electrode]
    axes: *axes
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "equilibrium closure, ierfc profile: pH 4, no electrolyte, 2 s (80 particles)", xlog: false}

# The reproduction report (issue 13): docs/reproduction.md, its figures and data, from real runs.
#   make report        (= nice .venv/bin/snakemake report --profile workflow/profiles/local --configfile config/report.yaml)
# Each section's runs are an ordinary campaign (content-hashed points under results/campaigns/<c>/, reused
# across invocations: an unchanged point never reruns). Prose may not contain literal numbers: paper
# numbers are {paper:KEY} (config/report_paper.yaml, with their line in paper.txt); measured ones come from
# the runs. PLACEHOLDERS: the Fig. 3 points and the beyond-the-paper scenes below are the shipped paper
# scenes with small edits; swap in the fig3_* and the beyond scenes when they land (base_scene / points).
# Cost at these settings (measured for fig4a_local, issue 11): a point takes 35-90 s at 0.02-0.5 mM and
# 5-6 min at 3.5 mM; the Fig. 3 coagulated point (8 mM, dt 3.6e-8 s) is 56 M steps per 2 s run (hours).
scenes: []
campaigns:
  # ---- Fig. 4a-c: the *_local campaigns (config/campaigns/fig4?_local.yaml), with two replicas
  fig4a_local:
    description: Fig. 4a, machine resolution
    base_scene: paper_stable
    set: &fig4_set   # the Fig. 4 base settings, shared below
      particles.count: 80
      domain.size_um: [20.0, 30.0]
      numerics.table_max_points: 60000
      process.duration_s: 2.0
    axes:
      suspension.mg_mM: [0.02, 0.1, 0.5, 3.5]
      domain.suspension.fraction: [0.2, 0.4]
    seeds: [1, 2]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "Fig. 4a: pH 4, 0.2 mA/cm2, 2 s (80 particles)", xlog: true}
  # ---- Fig. 3: the three states of the paper (PLACEHOLDER: the shipped paper scenes, 2 s)
  fig3:
    description: Fig. 3 triplet at the chosen preset
    base_scene: paper_stable
    points:
      - {label: stable}
      - {label: flocculated, suspension.mg_mM: 0.5}
      - {label: coagulated, suspension.mg_mM: 8.0, numerics.table_max_points: 60000}
    seeds: [1, 2, 3]
    preset: fast
    resources:
      run: {runtime_min: 1440, mem_mb: 3000}
  fig3_accurate:
    description: Fig. 3 triplet at the accurate preset (the settings' error)
    base_scene: paper_stable
    points:
      - {label: stable}
      - {label: flocculated, suspension.mg_mM: 0.5}
      - {label: coagulated, suspension.mg_mM: 8.0, numerics.table_max_points: 60000}
    seeds: [1, 2, 3]
    preset: accurate
    resources:
      run: {runtime_min: 2880, mem_mb: 4000}
  fig4b_local:
    description: Fig. 4b, machine resolution
    base_scene: paper_stable
    set: {<<: *fig4_set, numerics.table_inner_overlap: 0.04}
    axes:
      suspension.ph0: [2.5, 3.5, 4.5, 5.5]
      domain.suspension.fraction: [0.2, 0.4]
    seeds: [1, 2]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "Fig. 4b: Mg(OH)2 0.02 mM, 0.2 mA/cm2, 2 s (80 particles)", xlog: false}
  fig4c_local:
    description: Fig. 4c, machine resolution
    base_scene: paper_stable
    set: {<<: *fig4_set, suspension.mg_mM: 0.0, numerics.table_inner_overlap: 0.04}
    axes:
      process.current_density_mA_cm2: [0.2, 0.6, 1.0, 1.6]
      domain.suspension.fraction: [0.2, 0.4]
    seeds: [1, 2]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "Fig. 4c: no electrolyte, pH 4, 2 s (80 particles)", xlog: false}
  # ---- the two pH closures and the two profiles, on a small Fig. 4a sweep
  closures:
    description: paper vs equilibrium closure over the Fig. 4a electrolyte axis
    base_scene: paper_stable
    set: {<<: *fig4_set, domain.suspension.fraction: 0.3}
    axes:
      suspension.mg_mM: [0.02, 0.1, 0.5, 3.5]
      suspension.closure: [paper, equilibrium]
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
    figure: {title: "closures: pH 4, 0.2 mA/cm2, 2 s (80 particles)", xlog: true, ylog: false}
  profiles:
    description: linear (Eq. 13) vs exact (ierfc) Nernst-layer profile
    base_scene: paper_stable
    set: {<<: *fig4_set, domain.suspension.fraction: 0.3}
    points:
      - {label: linear_low, suspension.mg_mM: 0.1}
      - {label: exact_low, suspension.mg_mM: 0.1, effects: &exact [van_der_waals, double_layer, contact, drag, brownian, drift, {electrolysis: {profile: exact}}, electrode]}
      - {label: linear_high, suspension.mg_mM: 0.5}
      - {label: exact_high, suspension.mg_mM: 0.5, effects: *exact}
    seeds: [1]
    preset: fast
    resources:
      run: {runtime_min: 120, mem_mb: 2000}
  # ---- beyond the paper (PLACEHOLDERS until the beyond scenes land)
  three_d:
    description: 3D deposit (PLACEHOLDER scene)
    base_scene: paper_stable
    set: {particles.count: 120, process.duration_s: 2.0, numerics.table_max_points: 60000}
    points:
      - {label: three_d, domain.dimension: 3, domain.size_um: [12.0, 30.0, 12.0], domain.suspension.fraction: 0.2}
    seeds: [1, 2]
    preset: fast
    resources:
      run: {runtime_min: 600, mem_mb: 3000}
  polydisperse:
    description: monodisperse vs log-normal radii (PLACEHOLDER scene)
    base_scene: paper_stable
    set: *fig4_set
    points:
      - {label: monodisperse}
      - label: lognormal
        particles.size_classes: [{radius_nm: 323.9, fraction: 0.1666667}, {radius_nm: 420.0, fraction: 0.6666666},
                                 {radius_nm: 544.6, fraction: 0.1666667}]
    seeds: [1, 2]
    preset: fast
    resources:
      run: {runtime_min: 240, mem_mb: 2000}
  inertial:
    description: inertial (the paper's DEM) vs overdamped on the same scene (PLACEHOLDER scene)
    base_scene: paper_stable
    set: *fig4_set
    axes:
      integrator.style: [brownian, dem]
    seeds: [1, 2]
    preset: fast
    figure: {title: "inertial vs overdamped", xlog: false}
    resources:
      run: {runtime_min: 600, mem_mb: 2000}
resources:
  run: {runtime_min: 240, mem_mb: 2000}
report:
  title: "Reproducing the paper's simulations, and going beyond them"
  output: docs/reproduction.md
  command: "make report"
  paper_numbers: config/report_paper.yaml
  intro: >-
    This page is regenerated from real runs of this repository by one command (header). It reproduces
    the paper's Fig. 3 deposits and its Fig. 4 phase diagrams, runs both pH closures and both Nernst-layer
    profiles, and goes beyond the paper: deposits in three dimensions, polydisperse particles, replicas
    on every number, and the paper's inertial integrator against the overdamped one.
  sections:
    - id: fig3
      kind: fig3
      title: "Fig. 3: stable, flocculated and coagulated deposits"
      campaign: fig3
      accurate: fig3_accurate
      targets: {stable: fig3_stable, flocculated: fig3_flocculated, coagulated: fig3_coagulated}
      order: [coagulated, flocculated, stable]
      paper: >-
        In the stable state the particles form a highly ordered deposit; flocculated suspensions deposit
        a non-uniform packing of interconnected ordered domains; coagulated ones a loose network of
        DLA-like clusters. The two dimensional packing density in the three areas attains
        {paper:fig3_coagulated} % (coagulated), {paper:fig3_flocculated} % (flocculated) and
        {paper:fig3_stable} % (stable), against the hexagonal {paper:hexagonal} %.
      text: >-
        "Packing density in the three areas" is taken to mean the area fraction of the deposit band
        (epd analyze: the particles connected to the cathode, between the cathode and the front less one
        particle diameter, final frame), because the paper compares it with the hexagonal limit, which is
        a property of a deposit, not of a suspension zone. The classification is the analysis' state of
        the zone ahead of the deposit (final frame), the paper's scheme of Fig. 3. PLACEHOLDER: say how
        long each state ran and why (the deposit must form: the paper's coagulation times reach tens of
        seconds).
    - id: fig4a
      kind: phase_diagram
      title: "Fig. 4a: electrolyte concentration"
      campaign: fig4a_local
      axis: suspension.mg_mM
      paper: >-
        At pH {paper:fig4a_ph}, {paper:fig4a_j} mA/cm² and after {paper:fig4_time} s, the stable state is
        seen only at low electrolyte (about {paper:fig4a_stable_below} mmol/l); above
        {paper:fig4a_coagulated_above} mmol/l the suspension coagulates.
      boundaries:
        - paper: fig4a_stable_below
          label: "stable below"
          below: [stable]
          above: [flocculated, coagulated]
          reason: PLACEHOLDER (fill in from the runs).
        - paper: fig4a_coagulated_above
          label: "coagulated above"
          below: [stable, flocculated]
          above: [coagulated]
          reason: PLACEHOLDER (fill in from the runs).
    - id: fig4b
      kind: phase_diagram
      title: "Fig. 4b: initial pH"
      campaign: fig4b_local
      axis: suspension.ph0
      paper: >-
        Below pH {paper:fig4b_flocculated_below} the suspension is flocculated, between
        {paper:fig4b_stable_above} and {paper:fig4b_coagulated_above} stable, and above
        {paper:fig4b_coagulated_above} it comes quickly into the coagulated state.
      boundaries:
        - paper: fig4b_stable_above
          label: "flocculated below"
          below: [flocculated, coagulated]
          above: [stable]
          reason: PLACEHOLDER (fill in from the runs).
        - paper: fig4b_coagulated_above
          label: "coagulated above"
          below: [stable]
          above: [coagulated, flocculated]
          reason: PLACEHOLDER (fill in from the runs).
    - id: fig4c
      kind: phase_diagram
      title: "Fig. 4c: current density"
      campaign: fig4c_local
      axis: process.current_density_mA_cm2
      paper: >-
        Without electrolyte at pH {paper:fig4a_ph}: stable below {paper:fig4c_stable_below} mA/cm² with a
        very long coagulation time; still stable between {paper:fig4c_tc30_above} and
        {paper:fig4c_flocculated_above} mA/cm² but with t_c below {paper:tc_30} s; flocculated with t_c below
        {paper:tc_10} s above {paper:fig4c_flocculated_above} mA/cm²; fast coagulation above
        {paper:fig4c_coagulated_above} mA/cm².
      boundaries:
        - paper: fig4c_tc30_above
          label: "t_c < 30 s above"
          "on": t_c_class
          below: ["t_c > 30 s", "t_c not reached"]
          above: ["t_c < 30 s", "t_c < 10 s"]
          reason: PLACEHOLDER (fill in from the runs).
        - paper: fig4c_flocculated_above
          label: "flocculated above"
          below: [stable]
          above: [flocculated, coagulated]
          reason: PLACEHOLDER (fill in from the runs).
        - paper: fig4c_coagulated_above
          label: "coagulated above"
          below: [stable, flocculated]
          above: [coagulated]
          reason: PLACEHOLDER (fill in from the runs).
    - id: closures
      kind: phase_diagram
      title: "The two pH closures: the paper's and water equilibrium"
      campaign: closures
      axis: suspension.mg_mM
      paper: >-
        The paper closes the ion inventory with its printed relation (its Eqs. 12-13, with a dissociation
        constant K of the solution), which keeps the surface pH near five for tens of seconds.
      text: >-
        PLACEHOLDER: what changes in states and boundaries between the closures, which one this report
        argues for and why; Mg(OH)₂ precipitates at high pH near the cathode, which is not modelled
        today (it would remove Mg²⁺ and so lower the ionic strength where the pH is highest).
      boundaries:
        - paper: fig4a_stable_below
          label: "stable below"
          below: [stable]
          above: [flocculated, coagulated]
          reason: PLACEHOLDER (fill in from the runs).
        - paper: fig4a_coagulated_above
          label: "coagulated above"
          below: [stable, flocculated]
          above: [coagulated]
          reason: PLACEHOLDER (fill in from the runs).
    - id: profiles
      kind: compare
      title: "The two Nernst-layer profiles: linear and exact"
      campaign: profiles
      pairs: [[linear_low, exact_low], [linear_high, exact_high]]
      paper: The paper uses a linear profile inside the Nernst layer (its Eq. 13).
      text: >-
        The exact constant-flux solution (ierfc) has the same surface value and flux but holds all the
        produced hydroxide, the linear one only a fraction of it. PLACEHOLDER: what changes.
    - id: three_d
      kind: compare
      title: "Beyond the paper: 3D deposits"
      campaign: three_d
      reference: {paper: rcp_3d, label: random close packing}
      text: >-
        PLACEHOLDER: volume packing density of the deposit against random close packing, and Q6 (bond
        order; a crystal is far from the random value).
    - id: polydisperse
      kind: compare
      title: "Beyond the paper: polydisperse particles"
      campaign: polydisperse
      pairs: [[monodisperse, lognormal]]
      text: >-
        The log-normal radii have the width sigma_ln = {paper:poly_sigma_ln} (three classes). PLACEHOLDER:
        what changes in order and packing.
    - id: inertial
      kind: compare
      title: "Beyond the paper: inertial (the paper's DEM) against overdamped"
      campaign: inertial
      text: >-
        The same scene with the inertial integrator (Newton with drag, the paper's Eqs. 1-3) and the
        overdamped one (Brownian dynamics). PLACEHOLDER: whether the outcomes agree and at what cost.
    - id: settings
      kind: settings
      title: "Settings used and their measured error"
      campaign: fig3
      accurate: fig3_accurate
      text: >-
        The error of the chosen settings is measured on the Fig. 3 points, against the same points and
        seeds at the accurate preset (README, Accuracy and cost).
    - id: differences
      kind: differences
      title: "Where our results and the paper's differ, and why"
      text: >-
        PLACEHOLDER: model choices (felt potential, contact softening, held vdW force below h_min), the
        paper's ambiguities (its pH closure, the unstated field, the meaning of packing density in the
        three areas), numerics (time step, tables, state bins), and the smaller box.
    - id: cost
      kind: cost
      title: "Cost of every section"

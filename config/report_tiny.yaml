# The reproduction report at test size (tests/test_report.py): the sections of config/report.yaml on
# 30-particle scenes of 2 ms (config/scenes/tiny.yaml), 31 runs. Not physics: the machinery end to end.
#   .venv/bin/snakemake report --profile workflow/profiles/local --configfile config/report_tiny.yaml
scenes: []
campaigns:
  rt_fig3:
    base_scene: config/scenes/tiny.yaml
    points:
      - {label: stable}
      - {label: flocculated, suspension.mg_mM: 0.5}
      - {label: coagulated, suspension.mg_mM: 8.0}
    seeds: [1, 2, 3]
    preset: fast
  rt_fig3_accurate:
    base_scene: config/scenes/tiny.yaml
    points:
      - {label: stable}
      - {label: flocculated, suspension.mg_mM: 0.5}
      - {label: coagulated, suspension.mg_mM: 8.0}
    seeds: [1, 2]
    preset: accurate
  rt_fig4a:
    base_scene: config/scenes/tiny.yaml
    axes:
      suspension.mg_mM: [0.02, 0.5, 8.0]
      domain.suspension.fraction: [0.3]
    seeds: [1]
    preset: fast
    figure: {title: "tiny Fig. 4a", xlog: true}
  rt_fig4b:
    base_scene: config/scenes/tiny.yaml
    axes:
      suspension.ph0: [2.5, 4.0]
      domain.suspension.fraction: [0.3]
    seeds: [1]
    preset: fast
    figure: {title: "tiny Fig. 4b", xlog: false}
  rt_fig4c:
    base_scene: config/scenes/tiny.yaml
    set: {suspension.mg_mM: 0.0}
    axes:
      process.current_density_mA_cm2: [0.2, 1.6]
      domain.suspension.fraction: [0.3]
    seeds: [1]
    preset: fast
    figure: {title: "tiny Fig. 4c", xlog: false}
  rt_closures:
    base_scene: config/scenes/tiny.yaml
    axes:
      suspension.mg_mM: [0.02, 0.5]
      suspension.closure: [paper, equilibrium]
    seeds: [1]
    preset: fast
    figure: {title: "tiny closures", xlog: true, ylog: false}
  # one campaign for the compare sections (each selects its points): fewer runs in the test
  rt_beyond:
    base_scene: config/scenes/tiny.yaml
    points:
      - {label: base}
      - label: exact
        effects: [van_der_waals, double_layer, contact, drag, brownian, drift, {electrolysis: {profile: exact}}, electrode]
      - {label: three_d, domain.dimension: 3, domain.size_um: [8.0, 16.0, 8.0], domain.suspension.fraction: 0.2}
      - label: lognormal
        particles.size_classes: [{radius_nm: 340.0, fraction: 0.25}, {radius_nm: 420.0, fraction: 0.5},
                                 {radius_nm: 520.0, fraction: 0.25}]
      - {label: dem, integrator.style: dem}
    seeds: [1]
    preset: fast
resources:
  run: {runtime_min: 10, mem_mb: 500}
report:
  title: "Reproduction report (test size)"
  output: docs/reproduction.md
  command: "snakemake report --profile workflow/profiles/local --configfile config/report_tiny.yaml"
  paper_numbers: config/report_paper.yaml
  intro: >-
    Test-size report: the sections of config/report.yaml on tiny scenes. It checks the machinery, not
    the physics.
  sections:
    - id: fig3
      kind: fig3
      title: "Fig. 3: the three deposits"
      campaign: rt_fig3
      accurate: rt_fig3_accurate
      targets: {stable: fig3_stable, flocculated: fig3_flocculated, coagulated: fig3_coagulated}
      paper: >-
        The two dimensional packing density in the three areas attains {paper:fig3_coagulated} % (coagulated),
        {paper:fig3_flocculated} % (flocculated) and {paper:fig3_stable} % (stable).
      text: Packing density here is the deposit band's (epd analyze, final frame).
    - id: fig4a
      kind: phase_diagram
      title: "Fig. 4a: electrolyte"
      campaign: rt_fig4a
      paper: Stable below {paper:fig4a_stable_below} mM, coagulated above {paper:fig4a_coagulated_above} mM.
      boundaries:
        - {paper: fig4a_stable_below, label: "stable below", below: [stable], above: [flocculated, coagulated],
           reason: Tiny runs end before any state develops.}
        - {paper: fig4a_coagulated_above, label: "coagulated above", below: [stable, flocculated], above: [coagulated],
           reason: Tiny runs end before any state develops.}
    - id: fig4b
      kind: phase_diagram
      title: "Fig. 4b: initial pH"
      campaign: rt_fig4b
      boundaries:
        - {paper: fig4b_stable_above, label: "flocculated below", below: [flocculated], above: [stable],
           reason: Tiny runs.}
        - {paper: fig4b_coagulated_above, label: "coagulated above", below: [stable], above: [coagulated],
           reason: Tiny runs.}
    - id: fig4c
      kind: phase_diagram
      title: "Fig. 4c: current density"
      campaign: rt_fig4c
      boundaries:
        - {paper: fig4c_tc30_above, label: "t_c < 30 s above", "on": t_c_class,
           below: ["t_c > 30 s", "t_c not reached"], above: ["t_c < 30 s", "t_c < 10 s"], reason: Tiny runs.}
        - {paper: fig4c_flocculated_above, label: "flocculated above", below: [stable], above: [flocculated, coagulated],
           reason: Tiny runs.}
    - id: closures
      kind: phase_diagram
      title: "pH closures: paper vs equilibrium"
      campaign: rt_closures
      axis: suspension.mg_mM
      boundaries:
        - {paper: fig4a_stable_below, label: "stable below", below: [stable], above: [flocculated, coagulated],
           reason: Tiny runs.}
    - id: profiles
      kind: compare
      title: "Nernst-layer profiles: linear vs exact"
      campaign: rt_beyond
      select: [base, exact]
      pairs: [[base, exact]]
    - id: three_d
      kind: compare
      title: "3D deposits"
      campaign: rt_beyond
      select: [three_d]
      reference: {paper: rcp_3d, label: random close packing}
    - id: polydisperse
      kind: compare
      title: "Polydisperse particles"
      campaign: rt_beyond
      select: [base, lognormal]
      pairs: [[base, lognormal]]
    - id: inertial
      kind: compare
      title: "Inertial vs overdamped"
      campaign: rt_beyond
      select: [base, dem]
      pairs: [[base, dem]]
    - id: settings
      kind: settings
      title: "Settings and their error"
      campaign: rt_fig3
      accurate: rt_fig3_accurate
    - id: differences
      kind: differences
      title: "Where we differ from the paper, and why"
      text: Test size; nothing to argue.
    - id: cost
      kind: cost
      title: "Cost of every section"

# The reproduction report (issue 13): docs/reproduction.md, its figures and data, from real runs.
#   make report        (= nice .venv/bin/snakemake report --profile workflow/profiles/local --configfile config/report.yaml)
# Each section's runs are an ordinary campaign (content-hashed points under results/campaigns/<c>/, reused
# across invocations: an unchanged point never reruns). Prose may not contain literal numbers: paper
# numbers are {paper:KEY} (config/report_paper.yaml, with their line in paper.txt); measured ones come from
# the runs. This file lists exactly the runs the committed report was built from on the development
# machine (2 cores): three replicas of each Fig. 3 state, two of every other point. A campaign's preset replaces its base
# scene's values of the preset's keys (dt_safety, well resolution, tables, state bins, callback interval). Add seeds or axis
# values to extend it: only the new runs run.
scenes: []
campaigns:
  fig3:
    description: 'Fig. 3: the three states at equal bulk field, balanced preset'
    base_scene: fig3_stable
    points:
    - label: stable
    - label: flocculated
      suspension.mg_mM: 0.5
      process.current_density_mA_cm2: 1.5
    - label: coagulated
      suspension.mg_mM: 8.0
      process.current_density_mA_cm2: 20.0
      process.duration_s: 1.5
    seeds:
    - 1
    - 2
    - 3
    preset: balanced
    resources:
      run:
        runtime_min: 240
        mem_mb: 3000
  fig3_accurate:
    description: 'Fig. 3: the same three points at the accurate preset (the reference of the balanced runs)'
    base_scene: fig3_stable
    points:
    - label: stable
    - label: flocculated
      suspension.mg_mM: 0.5
      process.current_density_mA_cm2: 1.5
    - label: coagulated
      suspension.mg_mM: 8.0
      process.current_density_mA_cm2: 20.0
      process.duration_s: 1.5
      seeds:
      - 1
    seeds:
    - 1
    - 2
    - 3
    preset: accurate
    resources:
      run:
        runtime_min: 480
        mem_mb: 3000
  fig3_soft:
    description: 'The Fig. 3 coagulated point with a contact six times softer (the model choice that would triple
      its time step, which the contacts in the primary minimum set)'
    base_scene: fig3_stable
    set:
      numerics.contact_softening: 3.3e-07
      numerics.table_inner_overlap: 0.2
    points:
    - label: coagulated
      suspension.mg_mM: 8.0
      process.current_density_mA_cm2: 20.0
      process.duration_s: 1.5
    seeds:
    - 1
    - 2
    - 3
    preset: balanced
    resources:
      run:
        runtime_min: 120
        mem_mb: 3000
  fig3_fine_well:
    description: 'The Fig. 3 stable and flocculated points with the DLVO well resolved at the schema default
      (numerics.well_resolution_debye 0.1, a quarter of the time-step limit of balanced''s 0.2)'
    base_scene: fig3_stable
    set:
      numerics.well_resolution_debye: 0.1
    points:
    - label: stable
    - label: flocculated
      suspension.mg_mM: 0.5
      process.current_density_mA_cm2: 1.5
    seeds:
    - 1
    - 2
    - 3
    preset: balanced
    resources:
      run:
        runtime_min: 120
        mem_mb: 3000
  fig4a:
    description: 'Fig. 4a: Mg(OH)2 concentration at pH 4, 0.2 mA/cm2, 2 s'
    base_scene: paper_stable
    set: &id001
      particles.count: 80
      domain.size_um: &id002
      - 20.0
      - 30.0
      domain.suspension.fraction: 0.3
      process.duration_s: 2.0
      numerics.table_max_points: 60000
      numerics.contact_softening: 2.0e-06
      numerics.table_inner_overlap: 0.1
    axes:
      suspension.mg_mM:
      - 0.02
      - 0.1
      - 0.5
      - 1.0
      - 2.7
      - 8.0
    seeds:
    - 1
    - 2
    preset: fast
    resources:
      run:
        runtime_min: 120
        mem_mb: 2000
    figure:
      title: 'Fig. 4a: pH 4, 0.2 mA/cm2, 2 s (80 particles)'
      xlog: true
  fig4b:
    description: 'Fig. 4b: initial pH at Mg(OH)2 0.02 mM, 0.2 mA/cm2, 2 s'
    base_scene: paper_stable
    set:
      particles.count: 80
      domain.size_um: *id002
      domain.suspension.fraction: 0.3
      process.duration_s: 2.0
      numerics.table_max_points: 60000
      numerics.contact_softening: 2.0e-06
      # pH 5.5 reaches the primary minimum: its held contacts sink 3.4 % deep, beyond 0.1/3 (epd deck says so)
      numerics.table_inner_overlap: 0.12
    axes:
      suspension.ph0:
      - 2.5
      - 3.0
      - 3.5
      - 4.5
      - 5.5
    seeds:
    - 1
    - 2
    preset: fast
    resources:
      run:
        runtime_min: 120
        mem_mb: 2000
    figure:
      title: 'Fig. 4b: Mg(OH)2 0.02 mM, 0.2 mA/cm2, 2 s (80 particles)'
      xlog: false
  fig4c:
    description: 'Fig. 4c: current density at pH 4 without electrolyte, 2 s'
    base_scene: paper_stable
    set:
      particles.count: 80
      domain.size_um: *id002
      domain.suspension.fraction: 0.3
      process.duration_s: 2.0
      numerics.table_max_points: 60000
      numerics.contact_softening: 2.0e-06
      numerics.table_inner_overlap: 0.1
      suspension.mg_mM: 0.0
    axes:
      process.current_density_mA_cm2:
      - 0.2
      - 0.4
      - 0.8
      - 1.3
      - 1.6
    seeds:
    - 1
    - 2
    preset: fast
    resources:
      run:
        runtime_min: 120
        mem_mb: 2000
    figure:
      title: 'Fig. 4c: pH 4, no electrolyte, 2 s (80 particles)'
      xlog: false
  closures:
    description: the two pH closures and the two Nernst-layer profiles, Fig. 4c conditions
    base_scene: paper_stable
    set:
      particles.count: 80
      domain.size_um:
      - 20.0
      - 30.0
      domain.suspension.fraction: 0.3
      process.duration_s: 2.0
      suspension.mg_mM: 0.0
      numerics.table_max_points: 60000
      numerics.contact_softening: 2.0e-06
      numerics.table_inner_overlap: 0.12
    points:
    - label: paper_linear_j0p2
      process.current_density_mA_cm2: 0.2
    - label: paper_linear_j1p0
      process.current_density_mA_cm2: 1.0
    - label: paper_exact_j1p0
      process.current_density_mA_cm2: 1.0
      effects: &id003
      - van_der_waals
      - double_layer
      - contact
      - drag
      - brownian
      - drift
      - electrolysis:
          profile: exact
      - electrode
    - label: equilibrium_linear_j0p2
      process.current_density_mA_cm2: 0.2
      suspension.closure: equilibrium
      process.duration_s: 0.5
    - label: equilibrium_linear_j1p0
      process.current_density_mA_cm2: 1.0
      suspension.closure: equilibrium
      process.duration_s: 0.5
    - label: equilibrium_exact_j1p0
      process.current_density_mA_cm2: 1.0
      suspension.closure: equilibrium
      process.duration_s: 0.5
      effects: *id003
    seeds:
    - 1
    - 2
    preset: fast
    resources:
      run:
        runtime_min: 240
        mem_mb: 2000
  three_d:
    description: 3D deposit (deposit_3d)
    base_scene: deposit_3d
    points:
    - label: three_d
    seeds:
    - 1
    - 2
    resources:
      run:
        runtime_min: 240
        mem_mb: 3000
  polydisperse:
    description: log-normal radii against the monodisperse twin
    base_scene: config/scenes/monodisperse_twin.yaml
    points:
    - label: monodisperse
    - label: lognormal
      particles.size_distribution:
        median_nm: 420.0
        geometric_sd: 1.2
        classes: 4
    seeds:
    - 1
    - 2
    resources:
      run:
        runtime_min: 240
        mem_mb: 2000
  inertial:
    description: inertial (dem, the paper's DEM) against overdamped (brownian) on the same scene
    base_scene: integrator_brownian
    points:
    - label: overdamped
    - label: inertial
      integrator.style: dem
      numerics.dt_s: 2.3e-08
      numerics.callback_interval: 2174
    seeds:
    - 1
    - 2
    resources:
      run:
        runtime_min: 240
        mem_mb: 2000
  softening_paper:
    description: the paper scenes' contact softening (1e-5) on a coagulating suspension
    base_scene: paper_coagulated
    set: &id004
      particles.count: 80
      domain.size_um:
      - 20.0
      - 30.0
      process.duration_s: 0.2
      numerics.table_max_points: 60000
      numerics.table_inner_overlap: 0.06
      outputs.dump_interval_s: 0.005
    points:
    - label: coagulated_8mM
      numerics.contact_softening: 1.0e-05
    seeds:
    - 1
    - 2
    resources:
      run:
        runtime_min: 120
        mem_mb: 2000
  softening_report:
    description: the report's contact softening (2e-6) on the same suspension
    base_scene: paper_coagulated
    set: *id004
    points:
    - label: coagulated_8mM
      numerics.contact_softening: 2.0e-06
    seeds:
    - 1
    - 2
    resources:
      run:
        runtime_min: 120
        mem_mb: 2000
resources:
  run:
    runtime_min: 240
    mem_mb: 2000
report:
  title: Reproducing the paper's simulations, and going beyond them
  output: docs/reproduction.md
  command: make report
  paper_numbers: config/report_paper.yaml
  intro: 'This page is regenerated from real runs of this repository by one command (header). It reproduces the
    paper''s Fig. 3 deposits and its Fig. 4 phase diagrams, runs both pH closures and both Nernst-layer profiles,
    and goes beyond the paper: deposits in three dimensions, polydisperse particles, replicas on every number, and
    the paper''s inertial integrator against the overdamped one.'
  sections:
  - id: fig3
    kind: fig3
    title: 'Fig. 3: stable, flocculated and coagulated deposits'
    campaign: fig3
    accurate: fig3_accurate
    targets:
      stable: fig3_stable
      flocculated: fig3_flocculated
      coagulated: fig3_coagulated
    order:
    - coagulated
    - flocculated
    - stable
    paper: In the stable state the particles form a highly ordered deposit; flocculated suspensions deposit a non-uniform
      packing of interconnected ordered domains; coagulated ones a loose network of DLA-like clusters. The two dimensional
      packing density in the three areas attains {paper:fig3_coagulated} % (coagulated), {paper:fig3_flocculated}
      % (flocculated) and {paper:fig3_stable} % (stable), against the hexagonal {paper:hexagonal} %.
    text: 'Packing density in the three areas is taken as the area fraction of the deposit band of each suspension
      (the particles connected to the cathode, from one diameter above it to the front less one diameter, Voronoi
      cells, final frame): the paper compares it with the hexagonal limit, a property of a packed solid, and names
      it after the suspension it forms from. The zone ahead of the deposit keeps the suspension''s area fraction
      and could never reach the paper''s values. The state is the analysis'' state of the zone ahead of the deposit;
      when every particle has deposited it is the deposit''s own state, judged with the same felt-potential bonds
      (state_resolved). The paper never states its field, and at its current density the flocculated and coagulated
      suspensions (more electrolyte, higher conductivity) drift too slowly to deposit in its time. The three suspensions
      here therefore keep the electrolyte of the paper''s Fig. 4a states and share one bulk field, {paper:fig3_field}
      V/m, set through the current density (the paper names current density and mass flow among the controls of
      the state). Stable and flocculated ran the paper''s time, the coagulated suspension until its gel had been
      drawn onto the cathode. The coagulated point costs the most: its contacts in the primary minimum set the
      time step (the cluster contact limit), which no preset may exceed.'
  - id: fig4a
    kind: phase_diagram
    title: 'Fig. 4a: electrolyte concentration'
    campaign: fig4a
    axis: suspension.mg_mM
    paper: At pH {paper:fig4a_ph}, {paper:fig4a_j} mA/cm² and after {paper:fig4_time} s, the stable state is seen
      only at low electrolyte (about {paper:fig4a_stable_below} mmol/l); above {paper:fig4a_coagulated_above} mmol/l
      the suspension coagulates.
    boundaries:
    - paper: fig4a_stable_below
      label: stable below
      below:
      - stable
      above:
      - flocculated
      - coagulated
      reason: '-'
    - paper: fig4a_coagulated_above
      label: coagulated above
      below:
      - stable
      - flocculated
      above:
      - coagulated
      reason: '-'
  - id: fig4b
    kind: phase_diagram
    title: 'Fig. 4b: initial pH'
    campaign: fig4b
    axis: suspension.ph0
    paper: Below pH {paper:fig4b_flocculated_below} the suspension is flocculated, between {paper:fig4b_stable_above}
      and {paper:fig4b_coagulated_above} stable, and above {paper:fig4b_coagulated_above} it comes quickly into
      the coagulated state.
    boundaries:
    - paper: fig4b_stable_above
      label: flocculated below
      below:
      - flocculated
      - coagulated
      above:
      - stable
      reason: '-'
    - paper: fig4b_coagulated_above
      label: coagulated above
      below:
      - stable
      above:
      - coagulated
      - flocculated
      reason: 'No grid point above the paper''s boundary was run here: there the cathode bins lose their barrier,
        clusters in the primary minimum set the time step (the cluster contact limit) and one such point costs more
        than this machine''s budget for the report allowed; the cluster config (config/campaigns/fig4b_cluster.yaml)
        has the full axis.'
  - id: fig4c
    kind: phase_diagram
    title: 'Fig. 4c: current density'
    campaign: fig4c
    axis: process.current_density_mA_cm2
    paper: 'Without electrolyte at pH {paper:fig4a_ph}: stable below {paper:fig4c_stable_below} mA/cm² with a very
      long coagulation time; still stable between {paper:fig4c_tc30_above} and {paper:fig4c_flocculated_above} mA/cm²
      but with t_c below {paper:tc_30} s; flocculated with t_c below {paper:tc_10} s above {paper:fig4c_flocculated_above}
      mA/cm²; fast coagulation above {paper:fig4c_coagulated_above} mA/cm².'
    boundaries:
    - paper: fig4c_tc30_above
      label: t_c < 30 s above
      'on': t_c_class
      below:
      - t_c > 30 s
      - t_c not reached
      above:
      - t_c < 30 s
      - t_c < 10 s
      reason: 'No point coagulates within the simulated time: the runs last as long as the paper''s diagrams, and
        its coagulation times of tens of seconds lie beyond them, so t_c is not reached anywhere on this axis.'
    - paper: fig4c_flocculated_above
      label: flocculated above
      below:
      - stable
      above:
      - flocculated
      - coagulated
      reason: 'Every particle has deposited at these points, so the state is the deposit''s, judged with the same
        felt-potential bonds: the field presses deposited particles into the secondary minimum, which reads flocculated.'
    - paper: fig4c_coagulated_above
      label: coagulated above
      below:
      - stable
      - flocculated
      above:
      - coagulated
      reason: 'Under the paper''s closure the surface pH stays below the isoelectric point at every current density
        of the grid within the simulated time, so the particles keep their charge: the cathode bins become flocculated
        (secondary minimum) but never coagulate. The equilibrium closure does reach the isoelectric point (closures
        section), but there the particles reverse their charge and leave the cathode instead.'
  - id: closures
    kind: compare
    title: 'The two pH closures: the paper''s and water equilibrium'
    campaign: closures
    paper: The paper closes the ion inventory with its printed relation (its closure relations, with a dissociation
      constant K of the solution), which keeps the surface pH near five for tens of seconds.
    text: 'The paper closes the ion inventory with its printed relation, which keeps the surface pH within about
      one unit of the bulk for the whole run; water equilibrium (every hydroxide produced stays in the Nernst layer)
      raises it past the isoelectric point within a fraction of a second. Arriving particles then turn negative
      and are driven off the cathode, so no deposit forms at all, while the paper reports deposits under these conditions;
      the particles passing the isoelectric point near the cathode lose their barrier and coagulate there (t_c in
      the table).
      This report therefore argues for the paper''s closure as the one that reproduces its observations, and reads
      it as an effective description of a buffered, stirred or convected Nernst layer. Mg(OH)₂ precipitation is
      not modelled: with its solubility product {paper:ksp_mgoh2} it precipitates above pH ten or so at the electrolyte
      concentrations of Fig. 4a, which the paper''s closure never reaches near the cathode but the equilibrium closure
      reaches within seconds; there the model is incomplete (precipitation would remove magnesium ions and buffer
      the pH).'
    select:
    - paper_linear_j0p2
    - equilibrium_linear_j0p2
    - paper_linear_j1p0
    - equilibrium_linear_j1p0
    pairs:
    - - paper_linear_j0p2
      - equilibrium_linear_j0p2
    - - paper_linear_j1p0
      - equilibrium_linear_j1p0
  - id: profiles
    kind: compare
    title: 'The two Nernst-layer profiles: linear and exact'
    campaign: closures
    pairs:
    - - paper_linear_j1p0
      - paper_exact_j1p0
    - - equilibrium_linear_j1p0
      - equilibrium_exact_j1p0
    paper: The paper uses a linear profile inside the Nernst layer (its Eq. 13).
    text: The exact constant-flux solution (ierfc) has the same surface value and flux as the paper's linear Nernst
      profile (its Eq. 13) but holds all the produced hydroxide. Under the paper's closure the surface pH stays
      low, so the profile changes little; under the equilibrium closure both profiles pass the isoelectric point
      almost at once.
    select:
    - paper_linear_j1p0
    - paper_exact_j1p0
    - equilibrium_linear_j1p0
    - equilibrium_exact_j1p0
  - id: three_d
    kind: compare
    title: 'Beyond the paper: 3D deposits'
    campaign: three_d
    reference:
      paper: rcp_3d
      label: random close packing
    text: The same stable chemistry as the Fig. 4c points in a three-dimensional box. The deposit's volume packing
      is compared with random close packing of spheres; Q6 (Steinhardt bond order of the deposit) is near zero for
      a disordered packing and far from the crystal values (fcc, hcp). Particles keep gaps of tens of nanometres
      behind the double-layer barrier, which lowers the volume packing against hard spheres.
  - id: polydisperse
    kind: compare
    title: 'Beyond the paper: polydisperse particles'
    campaign: polydisperse
    pairs:
    - - monodisperse
      - lognormal
    text: Radii log-normal in number, median the paper's radius, geometric standard deviation {paper:poly_geometric_sd}
      (sigma_ln {paper:poly_sigma_ln}), as four equal-probability classes at their volume-mean radii, against the
      same scene with one radius. The packing analysis uses radical (Laguerre) cells.
  - id: inertial
    kind: compare
    title: 'Beyond the paper: inertial (the paper''s DEM) against overdamped'
    campaign: inertial
    text: 'The paper''s DEM integrates Newton''s equations with drag (its equations of motion); this tool''s default
      is overdamped Brownian dynamics. The same small stable deposit with both: the inertial run needs a time step
      well below the velocity relaxation time m/gamma (tens of nanoseconds for these particles), the overdamped
      one only the contact and potential limits, which is the cost ratio in the table.'
  - id: settings
    kind: settings
    title: Settings used and their measured error
    campaign: softening_report
    accurate: softening_paper
    text: 'The report''s runs use the fast or balanced preset (sections'' setup lines) and one model setting that
      differs from the paper_* scenes: the contact softening {paper:softening_report} instead of {paper:softening_paper_scenes},
      because in the primary minimum the contacts set the time step. Its effect is measured here on a coagulating
      suspension, the case where it matters, against the same seeds at the paper scenes'' softening. The presets''
      own errors are in the accuracy study (docs/studies/accuracy.md).'
  - id: settings_preset
    kind: settings
    title: The balanced preset against the accurate one on the Fig. 3 triplet
    campaign: fig3
    accurate: fig3_accurate
    text: 'The Fig. 3 runs use the balanced preset. The same three points at the accurate preset (half the smallest
      time-step limit, the callback ten times as often) are the reference of the accuracy study. The stable and
      flocculated points have three accurate replicas, the seeds of the balanced ones, so each difference of
      replica means is also given over its standard error: below two, the presets agree within the seed-to-seed
      noise. The coagulated point has one accurate run (its time step is half the hard contact limit, a run takes
      over an hour here), so its differences are to be read against the spread of the balanced replicas in the
      Fig. 3 section. Where the contacts in the primary minimum set the time step (the coagulated point), balanced
      runs at that hard limit and accurate at half of it.'
  - id: settings_fine_well
    kind: settings
    title: A finer resolution of the DLVO well on the stable and flocculated Fig. 3 points
    campaign: fig3_fine_well
    accurate: fig3_accurate
    text: 'The balanced preset resolves the DLVO well with the noise step at {paper:well_resolution_coarse} of the
      Debye length (the noise step''s root-mean-square length below that fraction); here it is {paper:well_resolution_default},
      the schema default, which accurate uses too (the limit grows as the square of the fraction), at the balanced
      preset otherwise, against the three accurate replicas of the same seeds: what the coarser well of balanced
      costs at the Fig. 3 size, beside the section above.'
  - id: settings_softer
    kind: settings
    title: A softer contact on the coagulated Fig. 3 point
    campaign: fig3_soft
    accurate: fig3
    text: 'The coagulated point is the Fig. 3 triplet''s most costly: its time step is the hard limit of close-packed
      contacts in the primary minimum, which grows as the contact softens. Here the contact softening is
      {paper:softening_softer} instead of {paper:softening_report} (tables from deeper overlaps, as the held Hertz
      overlap triples), three replicas of the same seeds at the balanced preset, against the Fig. 3 runs: the
      model choice that would be needed to bring the triplet near its time goal (docs/studies/accuracy.md).'
  - id: differences
    kind: differences
    title: Where our results and the paper's differ, and why
    text: 'Model choices: pair forces are the felt potential (tabulated DLVO with the van der Waals force held below
      a minimum gap), contacts are Hertzian with a softened modulus, and the dynamics is overdamped, while the paper
      uses an inertial DEM with unstated contact and cut-off choices. The paper''s ambiguities: its pH closure (taken
      as printed; water equilibrium gives no deposit at all), its field (never stated; here one bulk field for the
      three Fig. 3 suspensions), and the meaning of packing density in the three areas (here the deposit band).
      Numerics: the time step follows the stiffest interaction, tables have a stated force tolerance, the pH state
      is binned (state bins), and the boxes are smaller than the paper''s with one or few replicas, so phase boundaries
      are resolved only to the grids shown.'
  - id: cost
    kind: cost
    title: Cost of every section

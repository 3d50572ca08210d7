# The paper's numbers the reproduction report compares with (docs/reproduction.md). Every number the
# report quotes from the paper (or from a reference) is declared here with its source: the line of
# /work/shared/paper.txt (the paper's text as shipped to the project) and the words it stands in.
# Report prose refers to them as {paper:KEY}; the report never writes a paper number literally.
source: paper.txt
numbers:
  fig3_coagulated: {value: 51.6, unit: "%", line: 148, quote: "attains 51.6% from a coagulated"}
  fig3_flocculated: {value: 65.8, unit: "%", line: 148, quote: "65.8% from a flocculated"}
  fig3_stable: {value: 80.3, unit: "%", line: 148, quote: "80.3% from a stable suspension"}
  hexagonal: {value: 90.7, unit: "%", line: 148, quote: "maximum possible packing density of 90.7% (hexagonal closed packing)"}
  fig4_time: {value: 2, unit: "s", line: 158, quote: "at pH 4 after 2 s with a current load of 0.2 mA/cm^2"}
  fig4a_ph: {value: 4, unit: "", line: 158, quote: "a suspension at pH 4 after 2 s"}
  fig4a_j: {value: 0.2, unit: "mA/cm2", line: 158, quote: "a current load of 0.2 mA/cm^2"}
  fig4a_stable_below: {value: 0.1, unit: "mM", line: 158, quote: "only for low electrolyte concentrations (>0.1 mmol/l) the stable state"}
  fig4a_coagulated_above: {value: 2.7, unit: "mM", line: 158, quote: "exceeding 2.7 mmol/l the suspension falls into the coagulated state"}
  fig4b_flocculated_below: {value: 3, unit: "", line: 158, quote: "At pH < 3 the suspension is in the flocculated state"}
  fig4b_stable_above: {value: 3, unit: "", line: 158, quote: "Between 3 and 4.5 the suspension is in the stable state"}
  fig4b_coagulated_above: {value: 4.5, unit: "", line: 158, quote: "Above pH 4.5 ... comes quickly into the coagulated state (line 164)"}
  fig4c_stable_below: {value: 0.4, unit: "mA/cm2", line: 166, quote: "At current densities below 0.4 mA/cm^2 the suspension is in the stable state"}
  fig4c_tc30_above: {value: 0.4, unit: "mA/cm2", line: 166, quote: "Between 0.4 and 0.8 mA/cm² ... t_c fell below 30 s"}
  fig4c_flocculated_above: {value: 0.8, unit: "mA/cm2", line: 166, quote: "above 0.8 mA/cm² the suspension is in the flocculated state and t_c is below 10 s"}
  fig4c_coagulated_above: {value: 1.3, unit: "mA/cm2", line: 166, quote: "above 1.3 mA/cm² result in fast coagulation"}
  tc_10: {value: 10, unit: "s", line: 158, quote: "black symbols are for a coagulation transition time t_c < 10 s"}
  tc_30: {value: 30, unit: "s", line: 158, quote: "gray, t_c < 30 s and white, t_c > 30"}
  rcp_3d: {value: 0.64, unit: "", source: "random close packing of monodisperse spheres (Scott and Kilgour 1969); issue 13", quote: "random close packing ~0.64"}
  rcp_2d_lo: {value: 0.82, unit: "", source: "physics.md, Independent references: 2D disks", quote: "random close packing 0.82..0.84"}
  rcp_2d_hi: {value: 0.84, unit: "", source: "physics.md, Independent references: 2D disks", quote: "random close packing 0.82..0.84"}
  # our own choices that the report's prose states (not the paper's): declared here with their source
  poly_sigma_ln: {value: 0.18, unit: "", source: "our choice: workflow/epd/scenes/polydisperse.yaml (ln 1.2; four equal-probability classes)", quote: "log-normal width sigma_ln"}
  poly_geometric_sd: {value: 1.2, unit: "", source: "our choice: workflow/epd/scenes/polydisperse.yaml (four equal-probability classes at their volume-mean radii)", quote: "geometric standard deviation of the radii"}
  fig3_field: {value: 491, unit: "V/m", source: "our choice: workflow/epd/scenes/fig3_*.yaml (bulk field j/sigma, set by the current density)", quote: "the same bulk field in the three Fig. 3 suspensions"}
  softening_paper_scenes: {value: 1.0e-5, unit: "", source: "our choice: numerics.contact_softening of the paper_* scenes", quote: "contact softening of the paper scenes"}
  well_resolution_default: {value: 0.1, unit: "1/kappa", source: "our choice: the default of numerics.well_resolution_debye", quote: "the DLVO well resolution"}
  well_resolution_coarse: {value: 0.2, unit: "1/kappa", source: "our choice: numerics.well_resolution_debye of the balanced preset (epd/presets.py)", quote: "a coarser DLVO well resolution"}
  softening_softer: {value: 3.3e-7, unit: "", source: "our choice: campaign fig3_soft of config/report.yaml", quote: "a six times softer contact"}
  softening_report: {value: 2.0e-6, unit: "", source: "our choice: numerics.contact_softening of the fig3_* scenes and the report's sweeps", quote: "contact softening of the report"}
  ksp_mgoh2: {value: 5.6e-12, unit: "mol^3/l^3", source: "solubility product of Mg(OH)2 at 25 C (CRC Handbook)", quote: "Ksp of Mg(OH)2"}

# epd pipeline: single scenes and campaigns (sweeps into phase diagrams), locally or on Slurm.
#   local:  .venv/bin/snakemake --profile workflow/profiles/local --configfile config/campaigns/tiny.yaml
#   Slurm:  .venv/bin/snakemake --profile workflow/profiles/slurm --configfile config/campaigns/fig4a_cluster.yaml
# Config: config/config.yaml of this repository (the defaults, schema workflow/schemas/config.schema.yaml),
# then config/config.yaml of the working directory if it has one, then --configfile files and --config
# (merged key by key; see workflow/rules/common.smk). A `configfile:` directive would be skipped
# whenever --configfile is given, losing the defaults.

include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/campaign.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        expand("results/analysis/{scene}/analysis.json", scene=config["scenes"]),
        expand("results/campaigns/{campaign}/phase_diagram.png", campaign=list(CAMPAIGNS)),

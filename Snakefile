# Runs shipped or user scenes and analyses them: results/runs/<scene>/, results/analysis/<scene>/.
# Local:  .venv/bin/snakemake --cores 2
# Config: config/config.yaml (scenes to run); override with --config scenes='["paper_stable"]'.
# Sweeps into phase diagrams and the Slurm profile are the pipeline issue's; this is the base.
configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"


rule all:
    input:
        expand("results/analysis/{scene}/analysis.json", scene=config["scenes"]),

# Sweeps of scenes into phase diagrams (paper Fig. 4). The rules live in workflow/rules/*.smk.
# Run: .venv/bin/snakemake --cores 2   (or with --executor slurm on a cluster)
configfile: "config/config.yaml"

import glob

for _rules in sorted(glob.glob("workflow/rules/*.smk")):
    include: _rules

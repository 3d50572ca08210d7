# Local profile: this machine. snakemake --profile workflow/profiles/local --configfile config/campaigns/<c>.yaml
# Runs go on at most `cores` tasks at once (a 2-task MPI run takes 2); failed runs are reported
# while the others go on (keep-going); interrupted campaigns rerun only what is missing.
cores: 2
keep-going: true
rerun-incomplete: true
printshellcmds: false
show-failed-logs: true
latency-wait: 5
# run: jobs (scene files, manifests, report summaries: milliseconds of Python each) in a thread of this
# process instead of a fresh snakemake process apiece, which costs 1.5-2 s of start-up (12 s where Slurm's
# commands are installed but no controller answers: the slurm plugin's import calls scontrol)
force-use-threads: true

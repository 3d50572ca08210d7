# Local profile: this machine. snakemake --profile workflow/profiles/local --configfile config/campaigns/<c>.yaml
# Runs go on at most `cores` tasks at once (a 2-task MPI run takes 2); failed runs are reported
# while the others go on (keep-going); interrupted campaigns rerun only what is missing.
cores: 2
keep-going: true
rerun-incomplete: true
printshellcmds: false
show-failed-logs: true
latency-wait: 5
